#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# CHOLMOD's supernodal factorization against the simplicial one (issue 33
# item 5; docs/studies/2026-12-25-factor.md): K of the frictional confined
# specimen (assemble --matrix-market) at each size, factored by
# build/tests/bench_cholmod (simplicial LDL', the updatable factor K has
# today, and supernodal LL'), once with the BLAS the system resolves
# (libblas.so.3: the reference BLAS unless an alternative is set) and once
# with Debian's OpenBLAS when its library folder is there (package
# libopenblas0-pthread; OPENBLAS_NUM_THREADS=1: one core, as the runs).
# Usage: pipelines/bench-factor.sh   (env: FACTOR_SIZES="0 2600 5000 10000"
# (0: pack's default box), FACTOR_SEED=401, FACTOR_REPEATS=11, OPENBLAS_DIR
# (default /usr/lib/x86_64-linux-gnu/openblas-pthread), OUT=results/bench).
# Writes OUT/factor.tsv: size, dofs, blas, method, median and min CPU s, lnz, flops.
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/bin}
PROG=${BENCH_CHOLMOD:-$ROOT/build/tests/bench_cholmod}
SIZES=${FACTOR_SIZES:-0 2600 5000 10000}
SEED=${FACTOR_SEED:-401}
REPEATS=${FACTOR_REPEATS:-11}
OB=${OPENBLAS_DIR:-/usr/lib/x86_64-linux-gnu/openblas-pthread}
OUT=${OUT:-$ROOT/results/bench}
mkdir -p "$OUT"
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-factor.XXXXXX")
trap 'rm -rf "$work"' EXIT
[ -x "$PROG" ] || { echo "bench-factor.sh: $PROG missing (make bench builds it)" >&2; exit 1; }
tsv=$OUT/factor.tsv
printf 'size\tdofs\tblas\tmethod\tcpu_s_median\tcpu_s_min\tlnz\tflops\n' >"$tsv"
for n in $SIZES; do
    pk=(); [ "$n" -gt 0 ] && pk=(--grains "$n")
    "$BIN/pack" --seed "$SEED" "${pk[@]}" | "$BIN/cement" |
        "$BIN/assemble" --model frictional --loading confined --confinement 3 \
            --matrix-market "$work/K.mtx" >/dev/null
    dofs=$(awk '!/^%/ { print $1; exit }' "$work/K.mtx")
    blases=(system)
    [ -e "$OB/libblas.so.3" ] && blases+=(openblas)
    for b in "${blases[@]}"; do
        if [ "$b" = openblas ]; then
            OPENBLAS_NUM_THREADS=1 LD_LIBRARY_PATH=$OB "$PROG" "$work/K.mtx" "$REPEATS"
        else
            "$PROG" "$work/K.mtx" "$REPEATS"
        fi | awk -v n="$n" -v d="$dofs" -v b="$b" 'BEGIN { OFS = "\t" } { print n, d, b, $0 }' >>"$tsv"
    done
done
column -t -s $'\t' "$tsv"
