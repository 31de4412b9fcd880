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
LIB_SRC   := $(sort $(wildcard lib/*.c))
LIB_OBJ   := $(LIB_SRC:lib/%.c=$(BUILD)/lib/%.o)
TOOL_SRC  := $(sort $(wildcard tools/*.c))
TOOLS     := $(TOOL_SRC:tools/%.c=$(BIN)/%)
UNIT_SRC  := $(sort $(wildcard tests/unit_*.c))
UNITS     := $(UNIT_SRC:tests/%.c=$(BUILD)/tests/%)

.PHONY: all deps test unit clean bench check-asan check-valgrind fuzz
all: $(TOOLS)

# Installs the Debian packages when missing (apt-get as root, else a
# message naming them).  Cheap when everything is there.
deps:
	@DEB_PACKAGES="$(DEB_PACKAGES)" bash pipelines/ensure-deps.sh

$(BUILD)/lib/%.o: lib/%.c $(wildcard lib/*.h) config.mk | deps
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

$(BUILD)/libdem.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BIN)/%: tools/%.c $(BUILD)/libdem.a $(wildcard lib/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libdem.a $(LDLIBS)

$(BUILD)/tests/%: tests/%.c tests/unit.h $(BUILD)/libdem.a $(wildcard lib/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -Itests -o $@ $< $(BUILD)/libdem.a $(LDLIBS)

unit: $(UNITS)

# Every test: C unit tests and shell tests, each in a fresh folder.
test: deps all unit
	@BUILD=$(abspath $(BUILD)) BIN=$(abspath $(BIN)) PYTHON=$(PYTHON) GNUPLOT=$(GNUPLOT) \
	  bash tests/run.sh $(T)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, in its own build tree.
check-asan:
	$(MAKE) BUILD=build-asan BIN=build-asan/bin \
	  OPT="-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
	  LDFLAGS="-fsanitize=address,undefined" test

# The whole suite with every tool and unit test run under valgrind memcheck
# (wrapper scripts in build/valgrind-bin stand in for bin/).
VALGRIND := valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite
check-valgrind: all unit
	@rm -rf $(BUILD)/valgrind-bin && mkdir -p $(BUILD)/valgrind-bin
	@for t in $(TOOLS); do n=$$(basename $$t); \
	  printf '#!/bin/sh\nexec $(VALGRIND) %s "$$@"\n' "$(abspath $(BIN))/$$n" > $(BUILD)/valgrind-bin/$$n; \
	  chmod +x $(BUILD)/valgrind-bin/$$n; done
	@BUILD=$(abspath $(BUILD)) BIN=$(abspath $(BUILD)/valgrind-bin) PYTHON=$(PYTHON) GNUPLOT=$(GNUPLOT) \
	  DEM_WRAP="$(VALGRIND)" bash tests/run.sh $(T)

bench: all
	@bash pipelines/bench.sh

# Fuzz the stream reader (libFuzzer + ASan, clang) for FUZZ_SECONDS; the
# corpus starts from fixtures/fuzz-stream and crashes are kept there.
FUZZ_SECONDS ?= 60
FUZZ_SRC := lib/stream.c lib/util.c
fuzz: deps
	@mkdir -p build/fuzz build/fuzz/corpus
	clang -g -O1 -std=c11 -D_POSIX_C_SOURCE=200809L -Ilib -fsanitize=fuzzer,address,undefined \
	  -o build/fuzz/fuzz_stream tests/fuzz_stream.c $(FUZZ_SRC) -lm
	build/fuzz/fuzz_stream -max_total_time=$(FUZZ_SECONDS) -max_len=4096 \
	  -artifact_prefix=build/fuzz/ build/fuzz/corpus fixtures/fuzz-stream

clean:
	rm -rf build build-asan bin

include pipelines/experiments.mk
-include pipelines/slurm.mk
