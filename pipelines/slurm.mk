# SPDX-License-Identifier: GPL-2.0-or-later
# The experiment cases on a Slurm cluster (included by the top-level
# Makefile after pipelines/experiments.mk).  With RUNNER=slurm, `make CASE`
# builds the tools here, then writes and submits a job array with one task
# per specimen (each task runs `make <its curve.tsv>`, the rule a local run
# runs, on the shared filesystem) and an aggregate job, afterok on the
# array, that makes the ensemble tables, figures and report with
# RUNNER=local.  Specimens already up to date are not submitted, and a task
# whose target is up to date exits at once: make's own check decides.
#
#   make biaxial SEEDS=1-200 RUNNER=slurm [SLURM_PARTITION=short ...]
#   make slurm-status CASE=biaxial SEEDS=1-200   failed/timed-out tasks by seed
#   make biaxial SEEDS=1-200 RUNNER=slurm        again: resubmits only those
#   make test-slurm                              a single-node cluster here, slurm vs local
#
# Job scripts and logs: $(RESULTS)/slurm/<case>/ (array.sh, aggregate.sh,
# submit.sh to submit both again by hand, jobs.tsv, logs/).

SLURM_PARTITION ?=
SLURM_TIME      ?= 04:00:00
SLURM_MEM       ?= 2G
SLURM_THROTTLE  ?= 50
SLURM_ACCOUNT   ?=
# More sbatch options, one word each, for every job: e.g. SLURM_EXTRA="--qos=short".
SLURM_EXTRA     ?=
SLURM_AGGREGATE_TIME ?= $(SLURM_TIME)
# no: submit every task, even those already up to date (they exit at once).
SLURM_SKIP_DONE ?= yes
# no: submit the array only (e.g. to rerun a few seeds without the aggregate).
SLURM_AGGREGATE ?= yes
# no: write the job scripts, submit nothing.
SLURM_SUBMIT    ?= yes
SLURM_DIR       := $(RESULTS)/slurm
SLURM_REPO      := $(abspath $(CURDIR))

# The make variables given on this command line (PACK_OPTS, RESULTS, ...)
# go into every job's make command line; RUNNER, SEEDS, CASE and the
# SLURM_* options are the submission's own.
slurm_cmdline_vars := $(sort $(foreach v,$(.VARIABLES),$(if $(findstring command line,$(origin $(v))),$(v))))
slurm_job_vars := $(filter-out RUNNER SEEDS CASE SLURM_%,$(slurm_cmdline_vars))
define slurm_nl


endef
# $(call slurm_write_lists,DIR,TARGETS,NAME): the task list and the
# variables, one a line, in DIR/.NAME-targets and DIR/.NAME-vars.
slurm_write_lists = $(shell mkdir -p $(1))$(file >$(1)/.$(3)-targets,$(subst $(space),$(slurm_nl),$(strip $(2))))$(file >$(1)/.$(3)-vars,$(foreach v,$(slurm_job_vars),$(v)=$(value $(v))$(slurm_nl)))
space := $(empty) $(empty)

# A task never builds a tool (every task would race to compile it): the
# tools are built before submission, and the jobs' makes get SLURM_TASK=yes,
# which gives every tool an empty rule, so a tool is a plain file there: its
# time still makes the steps that use it out of date, but nothing rebuilds it.
ifeq ($(SLURM_TASK),yes)
$(TOOLS): ;
endif

slurm_submit_args = --repo '$(SLURM_REPO)' --make '$(MAKE)' --seeds '$(SEEDS)' \
	--partition '$(SLURM_PARTITION)' --time '$(SLURM_TIME)' --mem '$(SLURM_MEM)' \
	--throttle '$(SLURM_THROTTLE)' --account '$(SLURM_ACCOUNT)' --extra '$(SLURM_EXTRA)' \
	--aggregate-time '$(SLURM_AGGREGATE_TIME)' \
	--tools '$(TOOLS)' --skip-done '$(SLURM_SKIP_DONE)' \
	--with-aggregate '$(SLURM_AGGREGATE)' --submit '$(SLURM_SUBMIT)'

# The two halves of the uniaxial case on their own, as locally.
CASE_SEEDS_uniaxial-parallel      := $(call seeds_of,uniaxial-parallel)
CASE_DONE_uniaxial-parallel       := $(R)/uniaxial-parallel/ensemble.tsv
CASE_SEEDS_uniaxial-perpendicular := $(call seeds_of,uniaxial-perpendicular)
CASE_DONE_uniaxial-perpendicular  := $(R)/uniaxial-perpendicular/ensemble.tsv
SLURM_CASES := $(CASES) paper uniaxial-parallel uniaxial-perpendicular

ifeq ($(RUNNER),slurm)
# $(call slurm_case,CASE): `make CASE RUNNER=slurm`.
define slurm_case
$(1): deps $$(TOOLS)
	@$$(call slurm_write_lists,$$(SLURM_DIR)/$(1),$$(CASE_SEEDS_$(1)),submit)
	@bash pipelines/slurm/submit.sh --case $(1) --dir $$(SLURM_DIR)/$(1) \
	  --targets $$(SLURM_DIR)/$(1)/.submit-targets --vars $$(SLURM_DIR)/$(1)/.submit-vars \
	  --aggregate $$(CASE_DONE_$(1)) $$(slurm_submit_args)
endef
$(foreach c,$(SLURM_CASES),$(eval $(call slurm_case,$(c))))
endif

# make slurm-status CASE=biaxial [SEEDS=...]: state of every task of the
# case's SEEDS (done, failed, timed out, cancelled, pending, not submitted)
# and the command that reruns the ones not done.
.PHONY: slurm-status test-slurm
CASE ?=
slurm-status:
	@$(if $(filter $(SLURM_CASES),$(CASE)),,echo "slurm-status: CASE=$(CASE): use CASE=one of $(SLURM_CASES)" >&2; exit 2)
	@$(if $(filter $(SLURM_CASES),$(CASE)),$(call slurm_write_lists,$(SLURM_DIR)/$(CASE),$(CASE_SEEDS_$(CASE)),status))
	@bash pipelines/slurm/status.sh --case $(CASE) --dir $(SLURM_DIR)/$(CASE) \
	  --repo '$(SLURM_REPO)' --make '$(MAKE)' --results '$(RESULTS)' --seeds '$(SEEDS)' \
	  --targets $(SLURM_DIR)/$(CASE)/.status-targets --vars $(SLURM_DIR)/$(CASE)/.status-vars \
	  --aggregate '$(CASE_DONE_$(CASE))'

# A single-node Slurm cluster on this machine (root; installs slurm-wlm and
# munge if missing): a small ensemble through it and locally, compared byte
# for byte.  Not part of `make test`.
test-slurm: deps all
	@bash tests/slurm/run.sh
