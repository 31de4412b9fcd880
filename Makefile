# SPDX-License-Identifier: GPL-2.0-or-later
# Build the tools, run the tests, and run the experiments (pipelines/*.mk).
# `make` builds bin/*, `make test` runs every test, `make biaxial` runs the
# main experiment.  Missing Debian packages are installed first (as root)
# or named in a clear message.
include config.mk

SHELL := /bin/bash
.SHELLFLAGS := -o pipefail -ec
.DELETE_ON_ERROR:
.SUFFIXES:

# BUILD and BIN can point elsewhere (the sanitizer build uses its own).
BUILD     ?= build
BIN       ?= bin
LIB_SRC   := $(sort $(wildcard lib/*.c lib/*/*.c))
LIB_HDR   := $(wildcard lib/*.h lib/*/*.h)
LIB_OBJ   := $(LIB_SRC:lib/%.c=$(BUILD)/lib/%.o)
TOOL_SRC  := $(sort $(wildcard tools/*.c))
TOOLS     := $(TOOL_SRC:tools/%.c=$(BIN)/%)
UNIT_SRC  := $(sort $(wildcard tests/unit_*.c))
UNITS     := $(UNIT_SRC:tests/%.c=$(BUILD)/tests/%)

.PHONY: all deps deps-dev test unit clean bench check-asan check-valgrind fuzz
all: $(TOOLS)

# Manual pages: man/TOOL.1 from each tool's option table (`TOOL --help=man`,
# lib/opt.c), so a page says what --help says; `man -l man/load-step.1`.
# Generated like bin/ (not committed: .gitignore), and cheap, so `all` makes them.
MAN_PAGES := $(TOOL_SRC:tools/%.c=man/%.1)
.PHONY: man man-clean
all: man
man: $(MAN_PAGES)
man/%.1: $(BIN)/%
	@mkdir -p $(@D)
	$< --help=man > $@
clean: man-clean
man-clean:
	rm -rf man

# Installs the Debian packages when missing (apt-get as root, else a
# message naming them).  Cheap when everything is there.
deps:
	@DEB_PACKAGES="$(DEB_PACKAGES)" bash pipelines/ensure-deps.sh
deps-dev: deps
	@DEB_PACKAGES="$(DEV_PACKAGES)" bash pipelines/ensure-deps.sh

$(BUILD)/lib/%.o: lib/%.c $(LIB_HDR) config.mk | deps
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

$(BUILD)/libdem.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BIN)/%: tools/%.c $(BUILD)/libdem.a $(LIB_HDR)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libdem.a $(LDLIBS)

$(BUILD)/tests/%: tests/%.c tests/unit.h $(BUILD)/libdem.a $(LIB_HDR)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -Itests -o $@ $< $(BUILD)/libdem.a $(LDLIBS)

unit: $(UNITS)

# Every test: C unit tests and shell tests, each in a fresh folder.
# TEST_JOBS: tests run at once (tests/run.sh -j); TEST_TIMEOUT: seconds a
# test may take before it is killed and counted failed (0: no limit).
TEST_JOBS    ?= 1
TEST_TIMEOUT ?= 600
test: deps all unit
	@BUILD=$(abspath $(BUILD)) BIN=$(abspath $(BIN)) PYTHON=$(PYTHON) GNUPLOT=$(GNUPLOT) \
	  bash tests/run.sh -j $(TEST_JOBS) -t $(TEST_TIMEOUT) $(T)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, in its own build tree.
check-asan: deps-dev
	$(MAKE) BUILD=build-asan BIN=build-asan/bin \
	  OPT="-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
	  LDFLAGS="-fsanitize=address,undefined" test

# The whole suite with every tool and unit test run under valgrind memcheck
# (wrapper scripts in build/valgrind-bin stand in for bin/).
VALGRIND_TIMEOUT ?= 7200
VALGRIND := valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite
check-valgrind: deps-dev all unit
	@rm -rf $(BUILD)/valgrind-bin && mkdir -p $(BUILD)/valgrind-bin
	@for t in $(TOOLS); do n=$$(basename $$t); \
	  printf '#!/bin/sh\nexec $(VALGRIND) %s "$$@"\n' "$(abspath $(BIN))/$$n" > $(BUILD)/valgrind-bin/$$n; \
	  chmod +x $(BUILD)/valgrind-bin/$$n; done
	@BUILD=$(abspath $(BUILD)) BIN=$(abspath $(BUILD)/valgrind-bin) PYTHON=$(PYTHON) GNUPLOT=$(GNUPLOT) \
	  DEM_WRAP="$(VALGRIND)" bash tests/run.sh -j $(TEST_JOBS) -t $(VALGRIND_TIMEOUT) $(T)

# bench-factor.sh's program: CHOLMOD's simplicial against its supernodal
# factorization on a K of assemble --matrix-market (tests/bench_cholmod.c).
bench: all $(BUILD)/tests/bench_cholmod
	@bash pipelines/bench.sh
$(BUILD)/tests/bench_cholmod: tests/bench_cholmod.c config.mk
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -o $@ $< -lcholmod -lsuitesparseconfig
# One benchmark alone: make bench-large, make bench-factor (pipelines/bench-NAME.sh).
.PHONY: bench-large bench-factor
bench-large: all
	@bash pipelines/bench-large.sh
bench-factor: all $(BUILD)/tests/bench_cholmod
	@bash pipelines/bench-factor.sh

# Fuzzing (libFuzzer + ASan + UBSan, clang): one harness per tests/fuzz_NAME.c,
# seed corpus fixtures/fuzz-NAME/, kept crashing inputs fixtures/regress-NAME/.
# `make fuzz` runs each for FUZZ_SECONDS (new corpus entries and crashes go to
# build/fuzz/); `make fuzz-short` is the quick run for CI.  The same harnesses
# are built as plain replay programs ($(BUILD)/tests/fuzz_NAME, with
# tests/fuzz_main.c) that `make test` runs on the corpora (t_fuzz_regress).
FUZZ_SECONDS ?= 60
FUZZ_SHORT_SECONDS ?= 8
FUZZ_NAMES := $(sort $(patsubst tests/fuzz_%.c,%,$(filter-out tests/fuzz_main.c,$(wildcard tests/fuzz_*.c))))
FUZZ_REPLAY := $(FUZZ_NAMES:%=$(BUILD)/tests/fuzz_%)
FUZZ_BIN := $(FUZZ_NAMES:%=build/fuzz/fuzz_%)
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_CFLAGS := -g -O1 -std=c11 -D_POSIX_C_SOURCE=200809L -Ilib -Ilib/engine -Ilib/laws -Ilib/solver -I/usr/include/suitesparse $(FUZZ_SAN)
.PHONY: fuzz-short
unit: $(FUZZ_REPLAY)
$(BUILD)/tests/fuzz_%: tests/fuzz_%.c tests/fuzz_main.c tests/fuzz.h $(BUILD)/libdem.a $(LIB_HDR)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -Itests -o $@ $< tests/fuzz_main.c $(BUILD)/libdem.a $(LDLIBS)
build/fuzz/lib/%.o: lib/%.c $(LIB_HDR) | deps-dev
	@mkdir -p $(@D)
	clang $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c -o $@ $<
build/fuzz/libdem.a: $(LIB_SRC:lib/%.c=build/fuzz/lib/%.o)
	@rm -f $@
	ar rcs $@ $^
build/fuzz/fuzz_%: tests/fuzz_%.c tests/fuzz.h build/fuzz/libdem.a
	clang $(FUZZ_CFLAGS) -fsanitize=fuzzer -Itests -o $@ $< build/fuzz/libdem.a $(LDLIBS)
fuzz: deps-dev $(FUZZ_BIN)
	@for n in $(FUZZ_NAMES); do mkdir -p build/fuzz/corpus-$$n fixtures/fuzz-$$n; \
	  echo "fuzz_$$n: $(FUZZ_SECONDS) s"; \
	  build/fuzz/fuzz_$$n -max_total_time=$(FUZZ_SECONDS) -max_len=16384 -timeout=10 \
	    -rss_limit_mb=2048 -print_final_stats=0 -artifact_prefix=build/fuzz/$$n- \
	    build/fuzz/corpus-$$n fixtures/fuzz-$$n 2> build/fuzz/$$n.log \
	    || { tail -40 build/fuzz/$$n.log; echo "fuzz_$$n found a failure: build/fuzz/$$n-*"; exit 1; }; \
	  grep -E '^#[0-9]+.*DONE' build/fuzz/$$n.log | tail -1; done
fuzz-short:
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=$(FUZZ_SHORT_SECONDS)

clean:
	rm -rf build build-asan bin

include pipelines/experiments.mk
-include pipelines/slurm.mk
