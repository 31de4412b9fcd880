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

LIB_SRC   := $(sort $(wildcard lib/*.c))
LIB_OBJ   := $(LIB_SRC:lib/%.c=build/lib/%.o)
TOOL_SRC  := $(sort $(wildcard tools/*.c))
TOOLS     := $(TOOL_SRC:tools/%.c=bin/%)
UNIT_SRC  := $(sort $(wildcard tests/unit_*.c))
UNITS     := $(UNIT_SRC:tests/%.c=build/tests/%)

.PHONY: all deps test unit clean bench
all: $(TOOLS)

# Installs the Debian packages when missing (apt-get as root, else a
# message naming them).  Cheap when everything is there.
deps:
	@DEB_PACKAGES="$(DEB_PACKAGES)" bash pipelines/ensure-deps.sh

build/lib/%.o: lib/%.c $(wildcard lib/*.h) config.mk | deps
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

build/libdem.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

bin/%: tools/%.c build/libdem.a $(wildcard lib/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< build/libdem.a $(LDLIBS)

build/tests/%: tests/%.c tests/unit.h build/libdem.a $(wildcard lib/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -Itests -o $@ $< build/libdem.a $(LDLIBS)

unit: $(UNITS)

# Every test: C unit tests and shell tests, each in a fresh folder.
test: deps all unit
	@PYTHON=$(PYTHON) GNUPLOT=$(GNUPLOT) bash tests/run.sh

bench: all
	@bash pipelines/bench.sh

clean:
	rm -rf build bin

-include pipelines/experiments.mk
