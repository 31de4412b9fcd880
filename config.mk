# SPDX-License-Identifier: GPL-2.0-or-later
# Build configuration: the one small file to edit for another machine.
CC      ?= cc
OPT     ?= -O2
CFLAGS  ?= $(OPT) -g
CFLAGS  += -std=c11 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Werror
CPPFLAGS += -Ilib -Ilib/engine -Ilib/laws -Ilib/solver -I/usr/include/suitesparse
LDLIBS  += -lumfpack -lcholmod -lsuitesparseconfig -lgsl -lgslcblas -lm
# Debian's Python (meshio, numpy live there), not whatever python3 is first on PATH.
PYTHON  ?= /usr/bin/python3
GNUPLOT ?= gnuplot
# Debian packages the build, tests and experiments need.
DEB_PACKAGES = libsuitesparse-dev libgsl-dev gnuplot-nox python3-meshio
# ... and those the sanitizer, valgrind and fuzzing targets need.
DEV_PACKAGES = clang libclang-rt-14-dev valgrind
