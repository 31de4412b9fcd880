# SPDX-License-Identifier: GPL-2.0-or-later
# The experiments of the paper's section 5 as make rules (included by the
# top-level Makefile).  Each specimen is one chain of tools, one rule per
# step; the tools are prerequisites of the steps that run them, so
# rebuilding a tool reruns exactly the steps that use it.  Seeds are
# explicit: SEEDS="1 2 3" or a range SEEDS=1-8.
#
#   make biaxial                 Figs. 7-12: ratio 4:1, Table 2, flow bottom to top
#   make uniaxial-parallel       Figs. 15-16: Table 3, axial load (along the flow)
#   make uniaxial-perpendicular  Figs. 15-16: Table 3, lateral load (across the flow)
#   make stiffness-sweep         Fig. 13: K/K0 = 1.0, 0.8, 0.6, failure properties fixed
#   make cementation             Fig. 14 analogue: strong, medium, weak cement presets
#   make biaxial-frictional      biaxial under the frictional model (not the paper's rules:
#                                Coulomb contacts, shear teeth, the stability check)
#   make biaxial-contact         biaxial with broken bonds as contacts (not the paper's
#                                rule) and the paper's rules, both run past the peak
#   make biaxial-lab             the laboratory's test: frictional model, constant
#                                confinement, membrane, rough platens, updated geometry
#   make paper                   all of the above and results/REPORT.md
#   make size-effect             the claims against the specimen size (SIZES, GRAINS)
#   make biaxial SEEDS=1-8 -j2   an ensemble, in parallel
#   make paraview CASE=biaxial SEEDS=1   ParaView series of each seed's run
#                                (results/<case>/seed-<S>/paraview/)
#   make help                    these targets and their knobs
#
# Per seed: results/<case>/seed-<S>/ (streams *.dem, tables *.tsv, *.stats);
# per case: results/<case>/ensemble.tsv, summary.tsv and the figures.

SEEDS     ?= 1-3
RESULTS   ?= results
SEED_LIST := $(shell bash pipelines/seeds.sh '$(SEEDS)')
ifeq ($(strip $(SEED_LIST)),)
$(error SEEDS='$(SEEDS)' names no seed: use e.g. SEEDS="1 2 3" or SEEDS=1-8)
endif
# Specimen size for every case: GRAINS=N packs N grains in a box of the
# paper's aspect 1:2 (empty: the paper's 10 x 20 mm box, 0.4-0.6 mm grains,
# areal density 0.64, about 650 grains).  `make size-effect` measures what
# the size does to the claims and names the smallest size whose seed-to-seed
# scatter of the undeformed anisotropy log10(k_yy/k_xx) is below 0.1
# (results/size-effect/REPORT.md).  PACK_OPTS: further pack options (e.g.
# "--grains 1100"; a GRAINS given as well wins).
GRAINS    ?=
PACK_OPTS ?=
ifneq ($(GRAINS),)
ifeq ($(shell [[ '$(GRAINS)' =~ ^[1-9][0-9]*$$ ]] && echo ok),)
$(error GRAINS='$(GRAINS)' is not a number of grains: use e.g. GRAINS=10000)
endif
endif
# Stop each run when the load has fallen to this fraction of the peak after it.
POST_PEAK ?= 0.5
# Frame cadence (events between permeability evaluations) per scene.
FRAMES    ?= 1
PYTHON    ?= /usr/bin/python3
# Extra options of every flow step (e.g. --balance-tol).
FLOW_OPTS ?=
# The long runs (biaxial-lab, the stress paths, size-effect) write a progress
# line on stderr every PROGRESS seconds, so make shows them under way
# (load-step --progress: event, load factor, the peak so far and its event,
# axial strain, elapsed seconds); a run shorter than PROGRESS prints none.
# PROGRESS=0: silent.  (It is an argument of the run: the streams' history
# line records it.)
PROGRESS ?= 30
LONG_PROGRESS = $(if $(filter-out 0,$(PROGRESS)),--progress $(PROGRESS))
# Events at which crack-stats writes specimen tables (Figs. 7, 10, 11).
SPECIMEN_AT ?= 0,pre:0.75,peak,last

TABLE2 := --E 200 --G 400 --Ct 10 --Cs 20 --Cg 80
TABLE3 := --E 120 --G 120 --Ct 5 --Cs 20 --Cg 80

# $(call specimen,DIR,CEMENT_OPTS,ASSEMBLE_OPTS,LOADSTEP_OPTS,FLOW)
# Rules for every seed of one scene in DIR.  FLOW=yes computes permeability
# (a scene whose figures need no permeability computes none) and has the
# stream of `make paraview`: the same load-step run with the bonds'
# stiffness in its frames (--frame-bonds stiffness; paraview.py's kn, ks,
# fn, fs), flowed (paraview.dem, made only for make paraview, so loaded.dem
# and flowed.dem stay as they are).
SCENE_LOADSTEP = --until-post-peak $(POST_PEAK) --frames-every $(FRAMES)
# a run with --progress (the long ones) writes its stats with --stats=FILE
# and leaves its stderr (progress, warnings) to make; the others write the
# stats and warnings to the file through stderr, as before (their streams'
# history lines unchanged)
stats_to  = $(if $(findstring --progress,$(1)),--stats=$(2),--stats)
stderr_to = $(if $(findstring --progress,$(1)),,2> $(2))
define specimen
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(foreach f,cemented assembled loaded flowed,$(1)/seed-$(s)/$(f).dem))
$(1)/seed-%/cemented.dem: $(BIN)/pack $(BIN)/cement
	@mkdir -p $$(@D)
	$(BIN)/pack --seed $$* $(PACK_OPTS) $(if $(GRAINS),--grains $(GRAINS)) --format binary \
	  | $(BIN)/cement $(2) --stats > $$@ 2> $$(@D)/cement.stats
$(1)/seed-%/assembled.dem: $(1)/seed-%/cemented.dem $(BIN)/assemble
	$(BIN)/assemble $(3) --stats $$< > $$@ 2> $$(@D)/assemble.stats
$(1)/seed-%/loaded.dem: $(1)/seed-%/assembled.dem $(BIN)/load-step
	rm -f $$(@D)/stopped.txt; $(BIN)/load-step $(SCENE_LOADSTEP) $(4) $(call stats_to,$(4),$$(@D)/load-step.stats) $$< > $$@ $(call stderr_to,$(4),$$(@D)/load-step.stats) \
	  || { rc=$$$$?; bash pipelines/kept.sh $$$$rc $$@ $$(@D)/load-step.stats; }
ifeq ($(5),yes)
$(1)/seed-%/flowed.dem: $(1)/seed-%/loaded.dem $(BIN)/flow
	$(BIN)/flow $(FLOW_OPTS) --stats $$< > $$@ 2> $$(@D)/flow.stats
$(1)/seed-%/curve.tsv: $(1)/seed-%/flowed.dem $(BIN)/crack-stats
	$(BIN)/crack-stats --out $$(@D) --specimen-at $(SPECIMEN_AT) --stats $$< 2> $$(@D)/crack-stats.stats
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(1)/seed-$(s)/paraview.dem)
$(1)/seed-%/paraview.dem: $(1)/seed-%/assembled.dem $(BIN)/load-step $(BIN)/flow
	{ $(BIN)/load-step $(SCENE_LOADSTEP) $(4) --frame-bonds stiffness $$< \
	  || { rc=$$$$?; bash pipelines/kept.sh $$$$rc $$@; }; } \
	  | $(BIN)/flow $(FLOW_OPTS) > $$@
else
$(1)/seed-%/curve.tsv: $(1)/seed-%/loaded.dem $(BIN)/crack-stats
	$(BIN)/crack-stats --out $$(@D) --specimen-at $(SPECIMEN_AT) --stats $$< 2> $$(@D)/crack-stats.stats
endif
$(1)/ensemble.tsv: $(foreach s,$(SEED_LIST),$(1)/seed-$(s)/curve.tsv) pipelines/report.py
	$(PYTHON) pipelines/report.py --ensemble $(1)
endef

R := $(RESULTS)
$(eval $(call specimen,$(R)/biaxial,,--loading biaxial --ratio 4 $(TABLE2),,yes))
$(eval $(call specimen,$(R)/uniaxial-parallel,,--loading uniaxial-axial $(TABLE3),,yes))
$(eval $(call specimen,$(R)/uniaxial-perpendicular,,--loading uniaxial-lateral $(TABLE3),,yes))
SWEEP := 1.0 0.8 0.6
$(foreach k,$(SWEEP),$(eval $(call specimen,$(R)/stiffness-sweep/k$(k),,--loading biaxial --ratio 4 $(TABLE2) --stiffness-scale $(k),,yes)))
# Cementation presets (docs/MODEL.md): stronger, stiffer, thicker cement
# against weaker, softer, thinner, with Table 2 as the medium case.
CEMENT_strong   := --ratio 0.30
ASSEMBLE_strong := --E 300 --G 600 --Ct 15 --Cs 30 --Cg 80
CEMENT_medium   := --ratio 0.25
ASSEMBLE_medium := $(TABLE2)
CEMENT_weak     := --ratio 0.20
ASSEMBLE_weak   := --E 100 --G 200 --Ct 5 --Cs 10 --Cg 80
CEMENTS := strong medium weak
$(foreach c,$(CEMENTS),$(eval $(call specimen,$(R)/cementation/$(c),$(CEMENT_$(c)),--loading biaxial --ratio 4 $(ASSEMBLE_$(c)),,yes)))

# --- cases: the ensemble tables, then the figures of each scene.
# For each case: CASE_SEEDS_<case> lists the per-seed final files (one job
# each), CASE_DONE_<case> the aggregate it ends with (pipelines/slurm.mk
# runs the first as a job array and the second as a dependent job).
FIG := bash pipelines/figures.sh
CASES := biaxial uniaxial stiffness-sweep cementation
.PHONY: $(CASES) uniaxial-parallel uniaxial-perpendicular paper
seeds_of = $(foreach s,$(SEED_LIST),$(R)/$(1)/seed-$(s)/curve.tsv)
# comma-separated seed folders of a scene, for figures.sh LABEL=DIR,DIR
comma := ,
empty :=
space := $(empty) $(empty)
dirs_of = $(subst $(space),$(comma),$(foreach s,$(SEED_LIST),$(R)/$(1)/seed-$(s)))
FIRST_SEED := $(firstword $(SEED_LIST))

# The figures are the targets (their PNGs; figures.sh writes each vector
# file before its PNG, both by renaming a completed temporary), so a missing
# or interrupted figure is remade; figures.done (the aggregate of a case)
# follows them.  Every figure depends on the scripts that draw it.
# $(call gp_of,SCRIPT...): figures.sh, the shared gnuplot files and SCRIPT.gp
FIG_COMMON := pipelines/figures.sh pipelines/figures/common.gp pipelines/figures/funcs.gp
gp_of = $(FIG_COMMON) $(foreach n,$(1),pipelines/figures/$(n).gp)
RUN_GP := $(call gp_of,fig07 fig08 fig09 fig10 fig11 fig12 rose_panel)
run_figs = $(foreach f,07 08 09 10 11 12,$(1)/fig$(f).png)
CASE_SEEDS_biaxial := $(call seeds_of,biaxial)
CASE_DONE_biaxial  := $(R)/biaxial/figures.done
$(call run_figs,$(R)/biaxial) &: $(R)/biaxial/seed-$(FIRST_SEED)/curve.tsv $(RUN_GP)
	$(FIG) all $(R)/biaxial/seed-$(FIRST_SEED) $(R)/biaxial
$(R)/biaxial/fig09-ensemble.png: $(CASE_SEEDS_biaxial) $(call gp_of,fig09)
	$(FIG) fig09 $(R)/biaxial/fig09-ensemble $(foreach s,$(SEED_LIST),$(R)/biaxial/seed-$(s))
$(R)/biaxial/fig12-ensemble.png: $(CASE_SEEDS_biaxial) $(call gp_of,fig12 rose_panel)
	$(FIG) fig12 $(R)/biaxial/fig12-ensemble $(foreach s,$(SEED_LIST),$(R)/biaxial/seed-$(s))
$(R)/biaxial/figures.done: $(R)/biaxial/ensemble.tsv $(call run_figs,$(R)/biaxial) \
		$(R)/biaxial/fig09-ensemble.png $(R)/biaxial/fig12-ensemble.png
	@touch $@

CASE_SEEDS_uniaxial := $(call seeds_of,uniaxial-parallel) $(call seeds_of,uniaxial-perpendicular)
CASE_DONE_uniaxial  := $(R)/uniaxial/figures.done
$(R)/uniaxial/fig15.png: $(CASE_SEEDS_uniaxial) $(call gp_of,fig15)
	@mkdir -p $(@D)
	$(FIG) fig15 $(R)/uniaxial/fig15 parallel=$(call dirs_of,uniaxial-parallel) perpendicular=$(call dirs_of,uniaxial-perpendicular)
$(R)/uniaxial/fig16.png: $(CASE_SEEDS_uniaxial) $(call gp_of,fig16 rose_panel)
	@mkdir -p $(@D)
	$(FIG) fig16 $(R)/uniaxial/fig16 parallel=$(call dirs_of,uniaxial-parallel) perpendicular=$(call dirs_of,uniaxial-perpendicular)
$(R)/uniaxial/figures.done: $(R)/uniaxial-parallel/ensemble.tsv $(R)/uniaxial-perpendicular/ensemble.tsv \
		$(R)/uniaxial/fig15.png $(R)/uniaxial/fig16.png
	@touch $@

CASE_SEEDS_stiffness-sweep := $(foreach k,$(SWEEP),$(call seeds_of,stiffness-sweep/k$(k)))
CASE_DONE_stiffness-sweep  := $(R)/stiffness-sweep/figures.done
$(R)/stiffness-sweep/fig13.png: $(CASE_SEEDS_stiffness-sweep) $(call gp_of,fig13)
	$(FIG) fig13 $(R)/stiffness-sweep/fig13 $(foreach k,$(SWEEP),K/K0_$(k)=$(call dirs_of,stiffness-sweep/k$(k)))
$(R)/stiffness-sweep/figures.done: $(foreach k,$(SWEEP),$(R)/stiffness-sweep/k$(k)/ensemble.tsv) $(R)/stiffness-sweep/fig13.png
	@touch $@

CASE_SEEDS_cementation := $(foreach c,$(CEMENTS),$(call seeds_of,cementation/$(c)))
CASE_DONE_cementation  := $(R)/cementation/figures.done
$(R)/cementation/fig14.png: $(CASE_SEEDS_cementation) $(call gp_of,fig13)
	$(FIG) fig13 $(R)/cementation/fig14 $(foreach c,$(CEMENTS),$(c)=$(call dirs_of,cementation/$(c)))
$(R)/cementation/figures.done: $(foreach c,$(CEMENTS),$(R)/cementation/$(c)/ensemble.tsv) $(R)/cementation/fig14.png
	@touch $@

# --- beyond the paper's rules (docs/MODEL-frictional.md): the biaxial case with
# broken bonds as frictionless compression-only contacts (assemble --contact),
# and the paper's rules with the same stopping rule, so the two differ only in
# the contact.  The first fall of the saw-tooth below POST_PEAK x peak ends the
# paper-rule run a few events after the peak; these runs continue until the
# load stays below it for LONG_WINDOW events, or the axial strain reaches
# LONG_STRAIN (ten times the strain at peak of the paper-rule runs).
LONG_WINDOW ?= 25
LONG_STRAIN ?= 0.05
LONG_STOP := --post-peak-window $(LONG_WINDOW) --until-strain $(LONG_STRAIN)
$(eval $(call specimen,$(R)/biaxial-contact,,--loading biaxial --ratio 4 $(TABLE2) --contact,$(LONG_STOP),yes))
$(eval $(call specimen,$(R)/biaxial-long,,--loading biaxial --ratio 4 $(TABLE2),$(LONG_STOP),yes))
CASES += biaxial-contact
.PHONY: biaxial-contact
CASE_SEEDS_biaxial-contact := $(call seeds_of,biaxial-contact) $(call seeds_of,biaxial-long)
CASE_DONE_biaxial-contact  := $(R)/biaxial-contact/figures.done
$(call run_figs,$(R)/biaxial-contact) &: $(R)/biaxial-contact/seed-$(FIRST_SEED)/curve.tsv $(RUN_GP)
	$(FIG) all $(R)/biaxial-contact/seed-$(FIRST_SEED) $(R)/biaxial-contact
$(R)/biaxial-contact/fig09-ensemble.png: $(call seeds_of,biaxial-contact) $(call gp_of,fig09)
	$(FIG) fig09 $(R)/biaxial-contact/fig09-ensemble $(foreach s,$(SEED_LIST),$(R)/biaxial-contact/seed-$(s))
$(R)/biaxial-long/fig09-ensemble.png: $(call seeds_of,biaxial-long) $(call gp_of,fig09)
	$(FIG) fig09 $(R)/biaxial-long/fig09-ensemble $(foreach s,$(SEED_LIST),$(R)/biaxial-long/seed-$(s))
$(R)/biaxial-contact/figures.done: $(R)/biaxial-contact/ensemble.tsv $(R)/biaxial-long/ensemble.tsv \
		$(call run_figs,$(R)/biaxial-contact) $(R)/biaxial-contact/fig09-ensemble.png \
		$(R)/biaxial-long/fig09-ensemble.png
	@touch $@
$(R)/REPORT.md: $(R)/biaxial-contact/figures.done

# --- the frictional model (assemble --model frictional, docs/MODEL-frictional.md
# "The frictional model"; the stability check is on by default for its
# streams): the same biaxial specimens with the same longer stopping rule as
# biaxial-contact and biaxial-long, so the three differ only in the model.
$(eval $(call specimen,$(R)/biaxial-frictional,,--loading biaxial --ratio 4 $(TABLE2) --model frictional,$(LONG_STOP),yes))
CASES += biaxial-frictional
.PHONY: biaxial-frictional
CASE_SEEDS_biaxial-frictional := $(call seeds_of,biaxial-frictional)
CASE_DONE_biaxial-frictional  := $(R)/biaxial-frictional/figures.done
$(call run_figs,$(R)/biaxial-frictional) &: $(R)/biaxial-frictional/seed-$(FIRST_SEED)/curve.tsv $(RUN_GP)
	$(FIG) all $(R)/biaxial-frictional/seed-$(FIRST_SEED) $(R)/biaxial-frictional
$(R)/biaxial-frictional/fig09-ensemble.png: $(call seeds_of,biaxial-frictional) $(call gp_of,fig09)
	$(FIG) fig09 $(R)/biaxial-frictional/fig09-ensemble $(foreach s,$(SEED_LIST),$(R)/biaxial-frictional/seed-$(s))
$(R)/biaxial-frictional/figures.done: $(R)/biaxial-frictional/ensemble.tsv \
		$(call run_figs,$(R)/biaxial-frictional) $(R)/biaxial-frictional/fig09-ensemble.png
	@touch $@
$(R)/REPORT.md: $(R)/biaxial-frictional/figures.done

# --- the laboratory's test (docs/MODEL-boundaries.md, docs/MODEL-large.md):
# the frictional model at a constant confinement LAB_CONFINEMENT, its lateral
# stress a membrane's pressure, the platens rough (LAB_PLATEN_FRICTION), on the
# deformed geometry under displacement control to LAB_STRAIN: the shear band's
# configuration, beside the paper's rules.  Updated runs are slow (minutes a
# seed at the default size); collapse (exit 3) keeps the events.
LAB_CONFINEMENT     ?= 3
LAB_SIDES           ?= membrane
LAB_PLATEN_FRICTION ?= 0.5
LAB_STRAIN          ?= 0.03
LAB_ASSEMBLE := --loading confined --confinement $(LAB_CONFINEMENT) $(TABLE2) --model frictional \
  --sides $(LAB_SIDES) --platen-friction $(LAB_PLATEN_FRICTION)
LAB_LOADSTEP := --geometry updated --control displacement --post-peak-window $(LONG_WINDOW) \
  --until-strain $(LAB_STRAIN) $(LONG_PROGRESS)
$(eval $(call specimen,$(R)/biaxial-lab,,$(LAB_ASSEMBLE),$(LAB_LOADSTEP),yes))
CASES += biaxial-lab
.PHONY: biaxial-lab
CASE_SEEDS_biaxial-lab := $(call seeds_of,biaxial-lab)
CASE_DONE_biaxial-lab  := $(R)/biaxial-lab/figures.done
$(call run_figs,$(R)/biaxial-lab) &: $(R)/biaxial-lab/seed-$(FIRST_SEED)/curve.tsv $(RUN_GP)
	$(FIG) all $(R)/biaxial-lab/seed-$(FIRST_SEED) $(R)/biaxial-lab
$(R)/biaxial-lab/fig09-ensemble.png: $(call seeds_of,biaxial-lab) $(call gp_of,fig09)
	$(FIG) fig09 $(R)/biaxial-lab/fig09-ensemble $(foreach s,$(SEED_LIST),$(R)/biaxial-lab/seed-$(s))
# the stress-strain curve of every seed with its volumetric strain beside it
# (compaction positive: where it turns down the specimen dilates)
$(R)/biaxial-lab/stress-strain.png: $(call seeds_of,biaxial-lab) $(call gp_of,stress_strain)
	$(FIG) stress-strain $(R)/biaxial-lab/stress-strain \
	  "laboratory test, confinement σ_3 = $(LAB_CONFINEMENT) held: stress-strain and volumetric strain" \
	  $(foreach s,$(SEED_LIST),seed-$(s)=$(R)/biaxial-lab/seed-$(s))
$(R)/biaxial-lab/figures.done: $(R)/biaxial-lab/ensemble.tsv \
		$(call run_figs,$(R)/biaxial-lab) $(R)/biaxial-lab/fig09-ensemble.png \
		$(R)/biaxial-lab/stress-strain.png
	@touch $@
# make paper runs it beside the paper's rules (LAB=no leaves it out: the
# updated loop takes minutes a seed; a laboratory column left from an
# earlier run is then marked with the date of that run)
LAB ?= yes
ifeq ($(LAB),yes)
$(R)/REPORT.md: $(R)/biaxial-lab/figures.done
endif

# --- size effect: the claims against the specimen size.  Four
# scenes of the same specimens (seeds) at each size in SIZES (grains, box
# of aspect 1:2): biaxial (Table 2; F1, F2, F5, F7), biaxial with K/K0 = 0.6
# (F7), uniaxial-parallel and uniaxial-perpendicular (Table 3; F8).  Per size
# and seed, results/size-effect/n<N>/specimens/seed-<S>/ holds the cemented
# specimen (one for the four scenes) and top-flow.tsv, the share of the flow
# in the top 1 % of conduits of the undeformed specimen (`flow --pressures`,
# pipelines/top_flow.py); results/size-effect/n<N>/<scene>/seed-<S>/ the
# assembled stream and crack-stats' tables of the run, whose load-step, flow
# and crack-stats steps are one pipe (at 40 000 grains a run's stream is
# ~300 MB; none is kept).  The frame cadence grows with the size: a frame
# every max(1, N / SIZE_FRAME_GRAINS) events (~50-300 frames a run), plus
# frames at the pre-peak loads SIZE_FRAMES_AT.  report.py --size-effect
# writes size-effect.tsv (one row per size), seeds.tsv (one per size and
# seed) and REPORT.md; figures.sh draws size-effect.png.
# SIZES_UNDEFORMED: further sizes of which only the undeformed specimen is
# made and solved (anisotropy and flow shares, for the recommended size:
# cheap where the loaded runs are not).
# SIZES_UNDEFORMED follows SIZES: its default (100000 200000) goes with the
# default SIZES only, so SIZES=650 packs no 100 000-grain specimen (give
# SIZES_UNDEFORMED as well to have both)
SIZES_DEFAULT := 650 2600 10000 40000
SIZES ?= $(SIZES_DEFAULT)
ifeq ($(strip $(SIZES)),$(SIZES_DEFAULT))
SIZES_UNDEFORMED ?= 100000 200000
else
SIZES_UNDEFORMED ?=
endif
SIZE_LIST := $(strip $(SIZES))
SIZE_UNDEFORMED_LIST := $(filter-out $(SIZE_LIST),$(strip $(SIZES_UNDEFORMED)))
ifneq ($(filter size-effect,$(MAKECMDGOALS)),)
ifeq ($(SIZE_LIST),)
$(error SIZES is empty: use e.g. SIZES="650 2600 10000 40000")
endif
ifneq ($(shell for n in $(SIZE_LIST); do [[ $$n =~ ^[1-9][0-9]*$$ ]] || echo bad; done),)
$(error SIZES='$(SIZES)': give numbers of grains, e.g. SIZES="650 2600 10000 40000")
endif
ifneq ($(shell for n in $(SIZE_UNDEFORMED_LIST); do [[ $$n =~ ^[1-9][0-9]*$$ ]] || echo bad; done),)
$(error SIZES_UNDEFORMED='$(SIZES_UNDEFORMED)': give numbers of grains (or nothing), e.g. SIZES_UNDEFORMED=100000)
endif
endif
SIZE_FRAME_GRAINS ?= 2000
SIZE_FRAMES_AT ?= 0.25,0.5,0.6,0.7,0.8,0.9,0.95
SE := $(R)/size-effect
SIZE_SCENES := biaxial biaxial-k0.6 uniaxial-parallel uniaxial-perpendicular
SIZE_ASSEMBLE_biaxial                := --loading biaxial --ratio 4 $(TABLE2)
SIZE_ASSEMBLE_biaxial-k0.6           := --loading biaxial --ratio 4 $(TABLE2) --stiffness-scale 0.6
SIZE_ASSEMBLE_uniaxial-parallel      := --loading uniaxial-axial $(TABLE3)
SIZE_ASSEMBLE_uniaxial-perpendicular := --loading uniaxial-lateral $(TABLE3)
size_every = $(shell echo $$(( $(1) / $(SIZE_FRAME_GRAINS) > 1 ? $(1) / $(SIZE_FRAME_GRAINS) : 1 )))
# $(call size_undeformed,N): the cemented specimen and its conduit flows
define size_undeformed
$(SE)/n$(1)/specimens/seed-%/cemented.dem: $(BIN)/pack $(BIN)/cement
	@mkdir -p $$(@D)
	$(BIN)/pack --seed $$* $(PACK_OPTS) --grains $(1) --format binary \
	  | $(BIN)/cement --stats > $$@ 2> $$(@D)/cement.stats
$(SE)/n$(1)/specimens/seed-%/top-flow.tsv: $(SE)/n$(1)/specimens/seed-%/cemented.dem $(BIN)/flow pipelines/top_flow.py pipelines/paraview.py
	$(BIN)/flow $(FLOW_OPTS) --pressures --format binary $$< | $(PYTHON) pipelines/top_flow.py - $$@
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(SE)/n$(1)/specimens/seed-$(s)/cemented.dem)
endef
# $(call size_specimen,N): the rules of every scene and seed of size N
define size_specimen
$(call size_undeformed,$(1))
$(foreach c,$(SIZE_SCENES),
$(SE)/n$(1)/$(c)/seed-%/assembled.dem: $(SE)/n$(1)/specimens/seed-%/cemented.dem $(BIN)/assemble
	@mkdir -p $$(@D)
	$(BIN)/assemble $(SIZE_ASSEMBLE_$(c)) --stats $$< > $$@ 2> $$(@D)/assemble.stats
$(SE)/n$(1)/$(c)/seed-%/curve.tsv: $(SE)/n$(1)/$(c)/seed-%/assembled.dem $(BIN)/load-step $(BIN)/flow $(BIN)/crack-stats
	rm -f $$(@D)/stopped.txt; { $(BIN)/load-step --until-post-peak $(POST_PEAK) --frames-every $(call size_every,$(1)) \
	    --frames-at $(SIZE_FRAMES_AT) $(LONG_PROGRESS) --format binary --stats=$$(@D)/load-step.stats $$< \
	  || { rc=$$$$?; bash pipelines/kept.sh $$$$rc $$(@D) $$(@D)/load-step.stats; }; } \
	  | $(BIN)/flow $(FLOW_OPTS) --format binary --stats=$$(@D)/flow.stats \
	  | $(BIN)/crack-stats --out $$(@D) --specimen-at 0 --stats=$$(@D)/crack-stats.stats
)
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(foreach c,$(SIZE_SCENES),$(SE)/n$(1)/$(c)/seed-$(s)/assembled.dem))
endef
$(foreach n,$(SIZE_LIST),$(eval $(call size_specimen,$(n))))
$(foreach n,$(SIZE_UNDEFORMED_LIST),$(eval $(call size_undeformed,$(n))))
SIZE_SEEDS := $(foreach n,$(SIZE_LIST),$(foreach s,$(SEED_LIST),$(SE)/n$(n)/specimens/seed-$(s)/top-flow.tsv \
	$(foreach c,$(SIZE_SCENES),$(SE)/n$(n)/$(c)/seed-$(s)/curve.tsv))) \
	$(foreach n,$(SIZE_UNDEFORMED_LIST),$(foreach s,$(SEED_LIST),$(SE)/n$(n)/specimens/seed-$(s)/top-flow.tsv))
comma_list = $(subst $(space),$(comma),$(strip $(1)))
$(SE)/size-effect.tsv: $(SIZE_SEEDS) pipelines/report.py
	$(PYTHON) pipelines/report.py --size-effect $(SE) $(call comma_list,$(SIZE_LIST)) $(call comma_list,$(SEED_LIST)) \
	  $(or $(call comma_list,$(SIZE_UNDEFORMED_LIST)),-)
$(SE)/size-effect.png: $(SE)/size-effect.tsv $(call gp_of,size-effect)
	$(FIG) size-effect $(SE)/size-effect $(SE)/size-effect.tsv
.PHONY: size-effect
size-effect: deps $(SE)/size-effect.tsv $(SE)/size-effect.png
	@echo "size-effect: $(SE)/REPORT.md, $(SE)/size-effect.tsv, $(SE)/size-effect.png"
# the size-effect section of results/REPORT.md, when it was run
$(R)/REPORT.md: $(wildcard $(SE)/size-effect.tsv)

# --- stress paths of the laboratory (docs/MODEL-mechanics.md,
# "Non-proportional loading"), on the paper-size specimens (GRAINS, PACK_OPTS
# as for every case):
#   make hydrostatic   k_yy, k_xx and volumetric strain against the mean stress
#                      up to crushing, for the strong, medium (Table 2) and weak
#                      cement presets (F11; F10 at equal stress)
#   make confined      constant confinement at CONFINEMENTS, the axial load raised:
#                      stress-strain, k against axial stress, the failure envelope
#                      with its friction angle and cohesion fitted
#   make ratio-sweep   proportional ratios RATIOS: k/k0 at the peak and the largest
#                      pre-peak reduction against the ratio (F12)
#   make lab-path      the paper's multi-stage procedure: hydrostatic to LAB_S1, axial
#                      loading (along the flow) to LAB_FRACTION of the peak of the
#                      confined run at LAB_S1, unloading to LAB_S1, radial loading to
#                      LAB_S2, axial loading to failure
# Per seed: results/stress-paths/<scene>/seed-<S>/ (crack-stats tables, *.stats;
# load-step | flow | crack-stats is one pipe, no stream kept); per case the
# figures and tables of report.py --paths in results/stress-paths/ (REPORT.md:
# claims F11, F12 and F10 at equal stress, per seed).
CONFINEMENTS ?= 0 0.5 1 2 3
# further assemble options of the confined scenes (e.g. --friction-slope 0.5: a
# compressive branch of the bond envelope that grows with the normal stress)
CONFINED_OPTS ?=
RATIOS       ?= 1 2 4 8
LAB_S1       ?= 1
LAB_S2       ?= 2
LAB_FRACTION ?= 0.7
SP := $(R)/stress-paths
# the stress-path knobs are numbers: checked before any folder is made (a
# scene named after a bad value, e.g. sabc/, would stay behind)
SP_GOALS := hydrostatic confined ratio-sweep lab-path paper
ifneq ($(filter $(SP_GOALS),$(MAKECMDGOALS)),)
sp_bad = $(shell for v in $(2); do [[ $$v =~ ^[0-9]+([.][0-9]+)?$$ ]] || echo "$(1)='$(2)'"; done | head -1)
SP_BAD := $(strip $(call sp_bad,CONFINEMENTS,$(CONFINEMENTS)) $(call sp_bad,RATIOS,$(RATIOS)) \
	$(call sp_bad,LAB_S1,$(LAB_S1)) $(call sp_bad,LAB_S2,$(LAB_S2)) $(call sp_bad,LAB_FRACTION,$(LAB_FRACTION)))
ifneq ($(SP_BAD),)
$(error $(firstword $(SP_BAD)) is not a list of numbers (e.g. CONFINEMENTS="0 0.5 1 2 3"))
endif
endif
# $(call sp_cemented,PRESET): the cemented specimens of a cement preset
define sp_cemented
$(SP)/specimens/$(1)/seed-%/cemented.dem: $(BIN)/pack $(BIN)/cement
	@mkdir -p $$(@D)
	$(BIN)/pack --seed $$* $(PACK_OPTS) $(if $(GRAINS),--grains $(GRAINS)) --format binary \
	  | $(BIN)/cement $(CEMENT_$(1)) --stats > $$@ 2> $$(@D)/cement.stats
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(SP)/specimens/$(1)/seed-$(s)/cemented.dem)
endef
$(foreach c,$(CEMENTS),$(eval $(call sp_cemented,$(c))))
# $(call sp_scene,SCENE,PRESET,ASSEMBLE_OPTS,LOADSTEP_OPTS,EXTRA_DEPS): assemble,
# then load-step | flow | crack-stats (exit 3 of load-step keeps the events)
define sp_scene
$(SP)/$(1)/seed-%/assembled.dem: $(SP)/specimens/$(2)/seed-%/cemented.dem $(BIN)/assemble
	@mkdir -p $$(@D)
	$(BIN)/assemble $(3) --format binary --stats $$< > $$@ 2> $$(@D)/assemble.stats
$(SP)/$(1)/seed-%/curve.tsv: $(SP)/$(1)/seed-%/assembled.dem $(BIN)/load-step $(BIN)/flow $(BIN)/crack-stats $(5)
	rm -f $$(@D)/stopped.txt; { $(BIN)/load-step --frames-every $(FRAMES) $(4) $(LONG_PROGRESS) --format binary --stats=$$(@D)/load-step.stats $$< \
	  || { rc=$$$$?; bash pipelines/kept.sh $$$$rc $$(@D) $$(@D)/load-step.stats; }; } \
	  | $(BIN)/flow $(FLOW_OPTS) --format binary --stats=$$(@D)/flow.stats \
	  | $(BIN)/crack-stats --out $$(@D) --specimen-at 0 --stats=$$(@D)/crack-stats.stats
# the stream of make paraview CASE=stress-paths/SCENE: the same run with the
# bonds' stiffness in its frames, flowed (made only for make paraview)
$(SP)/$(1)/seed-%/paraview.dem: $(SP)/$(1)/seed-%/assembled.dem $(BIN)/load-step $(BIN)/flow $(5)
	{ $(BIN)/load-step --frames-every $(FRAMES) $(4) --frame-bonds stiffness $$< \
	  || { rc=$$$$?; bash pipelines/kept.sh $$$$rc $$@; }; } \
	  | $(BIN)/flow $(FLOW_OPTS) > $$@
SP_SCENES += stress-paths/$(1)
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(SP)/$(1)/seed-$(s)/assembled.dem $(SP)/$(1)/seed-$(s)/paraview.dem)
endef
SP_STOP := --until-post-peak $(POST_PEAK)
$(foreach c,$(CEMENTS),$(eval $(call sp_scene,hydrostatic/$(c),$(c),--loading hydrostatic $(ASSEMBLE_$(c)),$(SP_STOP),)))
# (and at LAB_S1, the confined run make lab-path takes its axial target from)
$(foreach k,$(sort $(CONFINEMENTS) $(LAB_S1)),$(eval $(call sp_scene,confined/s$(k),medium,--loading confined --confinement $(k) $(TABLE2) $(CONFINED_OPTS),$(SP_STOP),)))
$(foreach r,$(RATIOS),$(eval $(call sp_scene,ratio-sweep/r$(r),medium,--loading biaxial --ratio $(r) $(TABLE2),$(SP_STOP),)))
# the frictional model's variant of the proportional scenes (docs/MODEL-frictional.md
# "The frictional model"): the same specimens, seeds and
# stop rule, assembled with --model frictional (load-step turns the stability
# check on for its streams), under $(SP)/frictional/; the medium preset only
# (F11, F12). SP_FRICTIONAL=no leaves them out of make hydrostatic / ratio-sweep.
# The confined and lab-path scenes are non-proportional: load-step refuses the
# frictional model there (exit 2).
SP_FRICTIONAL ?= yes
# F11's frictional scene runs on past the first fall like biaxial-frictional
# (LONG_STOP): stopped at the first fall it ended after a few shear teeth of
# one bond, before any grain crushed
$(eval $(call sp_scene,frictional/hydrostatic/medium,medium,--loading hydrostatic $(ASSEMBLE_medium) --model frictional,$(SP_STOP) $(LONG_STOP),))
$(foreach r,$(RATIOS),$(eval $(call sp_scene,frictional/ratio-sweep/r$(r),medium,--loading biaxial --ratio $(r) $(TABLE2) --model frictional,$(SP_STOP),)))
# the lab path of each seed: the axial target from that seed's confined run at LAB_S1
$(SP)/lab-path/seed-%/path.tsv: $(SP)/confined/s$(LAB_S1)/seed-%/curve.tsv
	@mkdir -p $(@D)
	awk -F'\t' -v s1=$(LAB_S1) -v s2=$(LAB_S2) -v f=$(LAB_FRACTION) \
	  'NR==1{for(i=1;i<=NF;i++)h[$$i]=i; next} $$h["axial_stress"]>p{p=$$h["axial_stress"]} \
	   END{t=f*p; if(!(t>s1)){print "lab-path: " f " x peak " p " is not above LAB_S1 " s1 > "/dev/stderr"; exit 1} \
	       printf "# the paper'"'"'s multi-stage procedure (make lab-path)\nkind\tuntil\ttarget\n"; \
	       printf "hydrostatic\tstress\t%s\naxial\tstress\t%.9g\nunload-axial\tstress\t%s\n", s1, t, s1; \
	       printf "lateral\tstress\t%s\naxial\tnone\t-\n", s2}' $< > $@
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(SP)/lab-path/seed-$(s)/path.tsv $(SP)/lab-path/seed-$(s)/loaded.dem)
# (the loaded stream is kept: its stages section, the states between the events, is the
# unloading and reloading of the figure)
$(SP)/lab-path/seed-%/assembled.dem: $(SP)/specimens/medium/seed-%/cemented.dem $(BIN)/assemble
	@mkdir -p $(@D)
	$(BIN)/assemble --loading biaxial $(TABLE2) --format binary --stats $< > $@ 2> $(@D)/assemble.stats
$(SP)/lab-path/seed-%/loaded.dem: $(SP)/lab-path/seed-%/assembled.dem $(SP)/lab-path/seed-%/path.tsv $(BIN)/load-step
	rm -f $(@D)/stopped.txt; $(BIN)/load-step --frames-every $(FRAMES) --path $(@D)/path.tsv $(SP_STOP) $(LONG_PROGRESS) --format binary --stats=$(@D)/load-step.stats $< > $@ \
	  || { rc=$$?; bash pipelines/kept.sh $$rc $(@D) $(@D)/load-step.stats; }
$(SP)/lab-path/seed-%/paraview.dem: $(SP)/lab-path/seed-%/assembled.dem $(SP)/lab-path/seed-%/path.tsv $(BIN)/load-step $(BIN)/flow
	{ $(BIN)/load-step --frames-every $(FRAMES) --path $(@D)/path.tsv $(SP_STOP) --frame-bonds stiffness $< \
	  || { rc=$$?; bash pipelines/kept.sh $$rc $@; }; } \
	  | $(BIN)/flow $(FLOW_OPTS) > $@
SP_SCENES += stress-paths/lab-path
EXPERIMENT_INTERMEDIATES += $(foreach s,$(SEED_LIST),$(SP)/lab-path/seed-$(s)/paraview.dem)
$(SP)/lab-path/seed-%/curve.tsv: $(SP)/lab-path/seed-%/loaded.dem $(BIN)/flow $(BIN)/crack-stats $(BIN)/dem-cat
	$(BIN)/dem-cat --section stages $< > $(@D)/stages.tsv
	$(BIN)/flow $(FLOW_OPTS) --format binary --stats=$(@D)/flow.stats $< \
	  | $(BIN)/crack-stats --out $(@D) --specimen-at 0 --stats=$(@D)/crack-stats.stats
sp_seeds = $(foreach s,$(SEED_LIST),$(SP)/$(1)/seed-$(s)/curve.tsv)
sp_dirs = $(subst $(space),$(comma),$(foreach s,$(SEED_LIST),$(SP)/$(1)/seed-$(s)))
SP_REPORT := $(PYTHON) pipelines/report.py --paths $(SP)
PATHS_GP = $(call gp_of,$(1))
SP_SEEDS_hydrostatic := $(foreach c,$(CEMENTS),$(call sp_seeds,hydrostatic/$(c)))
SP_SEEDS_confined    := $(foreach k,$(CONFINEMENTS),$(call sp_seeds,confined/s$(k)))
SP_SEEDS_ratio-sweep := $(foreach r,$(RATIOS),$(call sp_seeds,ratio-sweep/r$(r)))
SP_SEEDS_lab-path    := $(call sp_seeds,lab-path)
SP_SEEDS_frictional/hydrostatic := $(call sp_seeds,frictional/hydrostatic/medium)
SP_SEEDS_frictional/ratio-sweep := $(foreach r,$(RATIOS),$(call sp_seeds,frictional/ratio-sweep/r$(r)))
$(SP)/hydrostatic/k-stress.png: $(SP_SEEDS_hydrostatic) $(call gp_of,paths_k)
	$(FIG) paths-k $(SP)/hydrostatic/k-stress axial_stress "mean stress σ_m" \
	  "hydrostatic loading: permeability against pressure" $(foreach c,$(CEMENTS),$(c)=$(call sp_dirs,hydrostatic/$(c)))
$(SP)/confined/k-stress.png: $(SP_SEEDS_confined) $(call gp_of,paths_k)
	$(FIG) paths-k $(SP)/confined/k-stress axial_stress "axial stress σ_1" \
	  "constant confinement: permeability against axial stress" $(foreach k,$(CONFINEMENTS),σ_3=$(k)=$(call sp_dirs,confined/s$(k)))
$(SP)/confined/k-strain.png: $(SP_SEEDS_confined) $(call gp_of,paths_k)
	$(FIG) paths-k $(SP)/confined/k-strain axial_strain "axial strain ε_a" \
	  "constant confinement: permeability against axial strain" $(foreach k,$(CONFINEMENTS),σ_3=$(k)=$(call sp_dirs,confined/s$(k)))
$(SP)/confined/stress-strain.png: $(SP_SEEDS_confined) $(call gp_of,stress_strain)
	$(FIG) stress-strain $(SP)/confined/stress-strain "constant confinement: stress-strain (seed $(FIRST_SEED))" \
	  $(foreach k,$(CONFINEMENTS),σ_3=$(k)=$(SP)/confined/s$(k)/seed-$(FIRST_SEED))
$(SP)/lab-path/stress-strain.png: $(SP)/lab-path/paths.done $(call gp_of,stress_strain)
	$(FIG) stress-strain $(SP)/lab-path/stress-strain "multi-stage path: stress-strain (events and stage ends)" \
	  $(foreach s,$(SEED_LIST),seed-$(s)=$(SP)/lab-path/seed-$(s)/path-curve)
$(SP)/lab-path/k-stress.png: $(SP_SEEDS_lab-path) $(call gp_of,paths_k)
	$(FIG) paths-k $(SP)/lab-path/k-stress axial_strain "axial strain ε_a (envelope)" \
	  "multi-stage path: permeability along the envelope" lab-path=$(call sp_dirs,lab-path)
# report.py --paths writes the tables (and REPORT.md); the figures of the
# tables follow them
$(SP)/%/paths.done: pipelines/report.py
	for d in $(SP)/$*/ $(SP)/$*/*/; do [ -z "$$(ls $$d/seed-*/curve.tsv 2>/dev/null)" ] || $(PYTHON) pipelines/report.py --ensemble $$d; done
	$(SP_REPORT) $* '$(call comma_list,$(SEED_LIST))' '$(call comma_list,$(CONFINEMENTS))' '$(call comma_list,$(RATIOS))'
	@touch $@
$(SP)/hydrostatic/paths.done: $(SP_SEEDS_hydrostatic)
$(SP)/confined/paths.done: $(SP_SEEDS_confined)
$(SP)/ratio-sweep/paths.done: $(SP_SEEDS_ratio-sweep)
$(SP)/lab-path/paths.done: $(SP_SEEDS_lab-path)
$(SP)/frictional/hydrostatic/paths.done: $(SP_SEEDS_frictional/hydrostatic)
$(SP)/frictional/ratio-sweep/paths.done: $(SP_SEEDS_frictional/ratio-sweep)
# the frictional tables: report.py --paths on $(SP)/frictional (its own
# REPORT.md); the paper's REPORT.md gives F11 and F12 a frictional row from them
$(SP)/frictional/%/paths.done: pipelines/report.py
	for d in $(SP)/frictional/$*/ $(SP)/frictional/$*/*/; do [ -z "$$(ls $$d/seed-*/curve.tsv 2>/dev/null)" ] || $(PYTHON) pipelines/report.py --ensemble $$d; done
	$(PYTHON) pipelines/report.py --paths $(SP)/frictional $* '$(call comma_list,$(SEED_LIST))' '$(call comma_list,$(CONFINEMENTS))' '$(call comma_list,$(RATIOS))'
	@touch $@
$(SP)/frictional/hydrostatic/k-stress.png: $(SP_SEEDS_frictional/hydrostatic) $(call sp_seeds,hydrostatic/medium) $(call gp_of,paths_k)
	$(FIG) paths-k $(SP)/frictional/hydrostatic/k-stress axial_stress "mean stress σ_m" \
	  "hydrostatic loading (medium): paper's rules and frictional model" \
	  paper=$(call sp_dirs,hydrostatic/medium) frictional=$(call sp_dirs,frictional/hydrostatic/medium)
$(SP)/frictional/ratio-sweep/ratio.png: $(SP)/frictional/ratio-sweep/paths.done $(call gp_of,ratio)
	$(FIG) ratio $(SP)/frictional/ratio-sweep/ratio $(SP)/frictional/ratio-sweep/ratio.tsv
ifeq ($(SP_FRICTIONAL),yes)
# the frictional tables first: the paper's report (REPORT.md) reads them
$(SP)/hydrostatic/paths.done: $(SP)/frictional/hydrostatic/paths.done
$(SP)/ratio-sweep/paths.done: $(SP)/frictional/ratio-sweep/paths.done
SP_FRIC_FIGS_hydrostatic := $(SP)/frictional/hydrostatic/k-stress.png
SP_FRIC_FIGS_ratio-sweep := $(SP)/frictional/ratio-sweep/ratio.png
endif
$(SP)/confined/envelope.png: $(SP)/confined/paths.done $(call gp_of,envelope)
	$(FIG) envelope $(SP)/confined/envelope $(SP)/confined/envelope.tsv $$(awk -F'\t' '$$1=="fit"{print $$2, $$3, $$4, $$5}' $(SP)/confined/fit.tsv)
$(SP)/ratio-sweep/ratio.png: $(SP)/ratio-sweep/paths.done $(call gp_of,ratio)
	$(FIG) ratio $(SP)/ratio-sweep/ratio $(SP)/ratio-sweep/ratio.tsv
.PHONY: hydrostatic confined ratio-sweep lab-path
hydrostatic: deps $(SP)/hydrostatic/paths.done $(SP)/hydrostatic/k-stress.png $(SP_FRIC_FIGS_hydrostatic)
	@echo "hydrostatic: $(SP)/hydrostatic/ and $(SP)/REPORT.md"
confined: deps $(SP)/confined/paths.done $(SP)/confined/k-stress.png $(SP)/confined/k-strain.png $(SP)/confined/envelope.png \
		$(SP)/confined/stress-strain.png
	@echo "confined: $(SP)/confined/ and $(SP)/REPORT.md"
ratio-sweep: deps $(SP)/ratio-sweep/paths.done $(SP)/ratio-sweep/ratio.png $(SP_FRIC_FIGS_ratio-sweep)
	@echo "ratio-sweep: $(SP)/ratio-sweep/ and $(SP)/REPORT.md"
lab-path: deps $(SP)/lab-path/paths.done $(SP)/lab-path/k-stress.png $(SP)/lab-path/stress-strain.png
	@echo "lab-path: $(SP)/lab-path/ and $(SP)/REPORT.md"

CASE_SEEDS_paper := $(foreach c,$(CASES),$(CASE_SEEDS_$(c)))
CASE_DONE_paper  := $(R)/REPORT.md

RUNNER ?= local
ifeq ($(RUNNER),local)
$(foreach c,$(CASES) paper,$(eval $(c): deps $$(CASE_DONE_$(c)) ; @echo "$(c): results in $(R)/"))
uniaxial-parallel: deps $(R)/uniaxial-parallel/ensemble.tsv
uniaxial-perpendicular: deps $(R)/uniaxial-perpendicular/ensemble.tsv
else ifneq ($(RUNNER),slurm)
$(error RUNNER=$(RUNNER): use local or slurm)
endif

$(R)/REPORT.md: $(R)/biaxial/figures.done $(R)/uniaxial/figures.done \
		$(R)/stiffness-sweep/figures.done $(R)/cementation/figures.done pipelines/report.py
	$(PYTHON) pipelines/report.py $(if $(filter yes,$(LAB)),,--earlier biaxial-lab) $(R)

# --- ParaView: `make paraview CASE=<scene> SEEDS=...` converts each seed's
# run (paraview.dem: flowed.dem's frames with their permeability and the
# bonds' kn, ks, from load-step --frame-bonds stiffness) into the
# .pvd / .vtu series of pipelines/paraview.py under
# results/<scene>/seed-<S>/paraview/, running the pipeline up to it first.
# The series is written to a temporary folder and renamed when complete.
SCENES := biaxial uniaxial-parallel uniaxial-perpendicular $(foreach k,$(SWEEP),stiffness-sweep/k$(k)) \
	$(foreach c,$(CEMENTS),cementation/$(c)) biaxial-contact biaxial-long biaxial-frictional biaxial-lab \
	$(SP_SCENES)
.PHONY: paraview help
ifneq ($(filter paraview,$(MAKECMDGOALS)),)
ifeq ($(filter $(CASE),$(SCENES)),)
$(error make paraview: CASE='$(CASE)' is not a scene: use CASE=one of $(SCENES))
endif
endif
paraview: deps $(foreach s,$(SEED_LIST),$(R)/$(CASE)/seed-$(s)/paraview/specimen_grains.pvd)
	@echo "paraview: series in $(foreach s,$(SEED_LIST),$(R)/$(CASE)/seed-$(s)/paraview/)"
$(R)/%/paraview/specimen_grains.pvd: $(R)/%/paraview.dem pipelines/paraview.py
	rm -rf $(@D).tmp
	$(PYTHON) pipelines/paraview.py --out $(@D).tmp $<
	rm -rf $(@D) && mv $(@D).tmp $(@D)

# --- make help: the experiment targets above and their knobs (keep this
# list in step with the rules).
define HELP_TEXT
Build and test:
  make                         the tools (bin/)
  make test [T=name]           every test (or those whose name contains name)
  make check-asan | check-valgrind | fuzz | bench | clean
Experiments (results in $(R)/; SEEDS="1 2 3" or SEEDS=1-8, default $(SEEDS)):
  make biaxial                 Figs. 7-12: ratio 4:1, Table 2, flow bottom to top
  make uniaxial                Figs. 15-16: both uniaxial cases and their figures
  make uniaxial-parallel       Table 3, axial load (along the flow): tables only
  make uniaxial-perpendicular  Table 3, lateral load (across the flow): tables only
  make stiffness-sweep         Fig. 13: K/K0 = $(SWEEP)
  make cementation             Fig. 14 analogue: $(CEMENTS) cement presets
  make biaxial-contact         broken bonds as contacts against the paper's rules, run past the peak
  make biaxial-frictional      the frictional model (--model frictional, stability check on), run
                               past the peak like biaxial-contact
  make biaxial-lab             the laboratory's test: frictional model at confinement
                               LAB_CONFINEMENT ($(LAB_CONFINEMENT)), --sides LAB_SIDES ($(LAB_SIDES)),
                               LAB_PLATEN_FRICTION ($(LAB_PLATEN_FRICTION)), updated geometry,
                               displacement control to LAB_STRAIN ($(LAB_STRAIN))
  make paper                   all of the above and $(R)/REPORT.md (LAB=no: without biaxial-lab)
  make size-effect             the claims against the specimen size: biaxial (K/K0 1.0, 0.6) and
                               both uniaxial cases at SIZES grains ($(SIZES)), table, figure and
                               recommended size in $(R)/size-effect/ (REPORT.md)
  make hydrostatic | confined | ratio-sweep | lab-path
                               stress paths: $(R)/stress-paths/ (REPORT.md: F11, F12,
                               F10 at equal stress); CONFINEMENTS ($(CONFINEMENTS)), RATIOS
                               ($(RATIOS)), CONFINED_OPTS, LAB_S1, LAB_S2, LAB_FRACTION;
                               hydrostatic, ratio-sweep also under the frictional model
                               (SP_FRICTIONAL=$(SP_FRICTIONAL): $(R)/stress-paths/frictional/)
  make paraview CASE=<scene>   ParaView series of each seed: $(R)/<scene>/seed-<S>/paraview/
                               scenes: $(SCENES)
  make calibrate ROCK=<name>   calibrate to fixtures/rocks/<name>.rock (CAL_SEEDS $(CAL_SEEDS),
                               CAL_GRAINS $(CAL_GRAINS)): material file, tables, figures and
                               REPORT.md in $(R)/calibrate/<name>/ (rocks: berea castlegate
                               bentheimer excavation kernriver saltwash); MODEL=paper|frictional|
                               flat-joint: under that model, in $(R)/calibrate/<name>-<model>/;
                               CAL_OPTS: further calibrate options (--max-evals 5)
  make lab-tests [MATERIAL=f]  unconfined compression, direct tension, k0 with a material file
  make help                    this list
Knobs: GRAINS (specimen size of every case: N grains at aspect 1:2; default the paper's
  10 x 20 mm box, ~650 grains; make size-effect names the recommended size), PACK_OPTS
  (further pack options), POST_PEAK ($(POST_PEAK)), FRAMES ($(FRAMES)), FLOW_OPTS,
  PROGRESS ($(PROGRESS): seconds between the progress lines of the long runs, 0 silent),
  SPECIMEN_AT ($(SPECIMEN_AT)), RESULTS ($(RESULTS)), RUNNER (local or slurm),
  SIZES, SIZES_UNDEFORMED ($(SIZES_UNDEFORMED): undeformed specimen only; default 100000 200000
  with the default SIZES, none when SIZES is given) and
  SIZE_FRAME_GRAINS ($(SIZE_FRAME_GRAINS): a frame every N / this events) of make size-effect,
  -j2 for parallel seeds
endef
export HELP_TEXT
help:
	@printf '%s\n' "$$HELP_TEXT"

# figures.sh replaces a figure only by renaming a complete one onto it, so
# make need not delete the figures of an interrupted or failed run: the
# ones left are complete (old or new), and a group with one left older than
# its inputs is redrawn by the next make.
.PRECIOUS: $(foreach c,biaxial biaxial-contact biaxial-frictional biaxial-lab,$(call run_figs,$(R)/$(c))) \
	$(foreach c,biaxial biaxial-contact biaxial-long biaxial-frictional biaxial-lab,$(R)/$(c)/fig09-ensemble.png) $(R)/biaxial/fig12-ensemble.png \
	$(R)/biaxial-lab/stress-strain.png \
	$(R)/uniaxial/fig15.png $(R)/uniaxial/fig16.png $(R)/stiffness-sweep/fig13.png $(R)/cementation/fig14.png \
	$(SE)/size-effect.png

# The streams between the steps are kept (not removed as intermediates),
# while a missing table or figure is always remade.  Last, so every scene
# defined above is in the list.
.SECONDARY: $(EXPERIMENT_INTERMEDIATES)

# ---- calibration to a rock file (calibrate; docs/MODEL-units.md) ----
# make calibrate ROCK=castlegate: calibrate to fixtures/rocks/$(ROCK).rock on
# CAL_SEEDS specimens of CAL_GRAINS grains; $(R)/calibrate/$(ROCK)/:
# material.txt (assemble --material), summary.tsv, achieved.tsv, seeds.tsv,
# curves.tsv, search.tsv, confined.tsv, calibration.png, envelope.png (with a
# friction-angle target), k-pressure.tsv and k-pressure.png (the predicted k
# against hydrostatic pressure over the measured k/k0), and REPORT.md.
# make calibrate ROCK=berea MODEL=flat-joint: every specimen under that
# material model (calibrate --model; docs/MODEL-calibration.md), in
# $(R)/calibrate/$(ROCK)-$(MODEL)/; MODEL unset: the rock file's model line.
# CAL_OPTS: further calibrate options (e.g. --max-evals 5, --joint-elements 8);
# as with CAL_SEEDS, a changed value does not redo a finished calibration.
# make lab-tests MATERIAL=FILE: the standard tests (unconfined compression,
# direct tension, k0) with a material file (default: Table 2) in $(R)/lab-tests/.
ROCK       ?= castlegate
CAL_SEEDS  ?= 1-8
CAL_GRAINS ?= 650
MATERIAL   ?=
MODEL      ?=
CAL_OPTS   ?=
CAL_DIR    := $(R)/calibrate/$(ROCK)$(if $(MODEL),-$(MODEL))
.PHONY: calibrate lab-tests
calibrate: $(CAL_DIR)/calibration.png
	@echo "calibrate: the report is $(CAL_DIR)/REPORT.md"
$(CAL_DIR)/calibration.png: fixtures/rocks/$(ROCK).rock $(BIN)/calibrate pipelines/calibrate.sh \
		pipelines/calibrate-report.sh
	$(if $(CAL_OPTS),CAL_OPTS='$(CAL_OPTS)' )bash pipelines/calibrate.sh $(BIN) $< $(CAL_DIR) '$(CAL_SEEDS)' $(CAL_GRAINS)$(if $(MODEL), $(MODEL))
lab-tests: $(BIN)/calibrate
	@mkdir -p $(R)/lab-tests
	$(if $(MATERIAL),,printf 'demrock-material 1\n# Table 2\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' > $(R)/lab-tests/table2.txt)
	$(BIN)/calibrate --predict $(if $(MATERIAL),$(MATERIAL),$(R)/lab-tests/table2.txt) \
	  --seeds '$(CAL_SEEDS)' --grains $(CAL_GRAINS) --out $(R)/lab-tests > $(R)/lab-tests/summary.tsv
