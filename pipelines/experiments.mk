# SPDX-License-Identifier: GPL-2.0-or-later
# The experiments of the paper's section 5 as make rules (included by the
# top-level Makefile).  Each specimen is one chain of tools, one rule per
# step; tools are prerequisites of the steps that run them, so rebuilding a
# tool reruns exactly what used it.  Seeds are explicit: SEEDS="1 2 3".
#
#   make biaxial                  Figs. 7-12, ratio 4:1, Table 2
#   make biaxial SEEDS="1 2 3 4"  an ensemble, in parallel under make -j
#
# Results land in results/<case>/seed-<S>/ (streams, tables) and
# results/<case>/ (ensemble tables and figures).

SEEDS     ?= 1 2 3
RESULTS   ?= results
# Specimen: the paper's 10 x 20 mm box, 0.4-0.6 mm grains, density 0.64.
PACK_OPTS ?=
CEMENT_OPTS ?=
# Table 2 (biaxial) and the procedure: stop at 50 % of peak after the peak.
BIAXIAL_ASSEMBLE ?= --loading biaxial --ratio 4 --E 200 --G 400 --Ct 10 --Cs 20 --Cg 80
LOADSTEP_OPTS ?= --until-post-peak 0.5
FIGURES   := bash pipelines/figures.sh

P := $(RESULTS)

.PHONY: biaxial experiments-help
experiments-help:
	@sed -n '2,14p' pipelines/experiments.mk

# --- one specimen: pack -> cement (-> assemble -> load-step -> flow -> crack-stats)
$(P)/%/cemented.dem: bin/pack bin/cement
	@mkdir -p $(@D)
	bin/pack --seed $(lastword $(subst -, ,$(notdir $*))) $(PACK_OPTS) --format binary \
	  | bin/cement $(CEMENT_OPTS) --stats > $@ 2> $(@D)/cement.stats

$(P)/biaxial/%/assembled.dem: $(P)/biaxial/%/cemented.dem bin/assemble
	bin/assemble $(BIAXIAL_ASSEMBLE) $< > $@

$(P)/biaxial/%/loaded.dem: $(P)/biaxial/%/assembled.dem bin/load-step
	bin/load-step $(LOADSTEP_OPTS) --stats $< > $@ 2> $(@D)/load-step.stats

$(P)/biaxial/%/flowed.dem: $(P)/biaxial/%/loaded.dem bin/flow
	bin/flow --stats $< > $@ 2> $(@D)/flow.stats

$(P)/biaxial/%/curve.tsv: $(P)/biaxial/%/flowed.dem bin/crack-stats
	bin/crack-stats --out $(@D) --stats $< > /dev/null 2> $(@D)/crack-stats.stats

BIAXIAL_CURVES := $(foreach s,$(SEEDS),$(P)/biaxial/seed-$(s)/curve.tsv)
biaxial: deps $(BIAXIAL_CURVES)
	@echo "biaxial: results in $(P)/biaxial/"
