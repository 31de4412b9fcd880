#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The updated geometry's cost (issue 33 item 5; docs/PERFORMANCE.md "The
# updated loop's cost"): the frictional model at constant confinement S,
# --geometry updated --control displacement --until-strain 0.03 (the
# commands of pipelines/study-large.sh), one run per seed and boundary
# (rigid platens; the laboratory's --sides membrane --platen-friction 0.5),
# and per run the user CPU seconds of load-step alone, its exit code, and
# the factorization stats (seconds_factor, seconds_factor_share, factorizations,
# lu_factorizations, krylov_iterations; absent from a build without them:
# "-").  Then per boundary the median, min and max of the user CPU over the
# seeds and the median factor share.
# Usage: pipelines/bench-large.sh   (env: LARGE_SEEDS="401 ... 408",
# LARGE_GRAINS=0 (0: pack's default box), LARGE_SIDES="rigid membrane",
# LARGE_CONF=3, LARGE_OPTS (more load-step options), BIN (the tools,
# default ./bin), OUT=results/bench, TAG (names the tables: large-TAG-*.tsv),
# JOBS (runs at once, default 1: user CPU is the figure, one core a run)).
# Writes OUT/large-TAG-runs.tsv (every run) and OUT/large-TAG.tsv.
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/bin}
SEEDS=${LARGE_SEEDS:-401 402 403 404 405 406 407 408}
GRAINS=${LARGE_GRAINS:-0}
SIDES=${LARGE_SIDES:-rigid membrane}
CONF=${LARGE_CONF:-3}
OUT=${OUT:-$ROOT/results/bench}
TAG=${TAG:-default}
JOBS=${JOBS:-1}
mkdir -p "$OUT"
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-large.XXXXXX")
trap 'rm -rf "$work"' EXIT
export BIN GRAINS CONF work LARGE_OPTS
one() { # SIDES SEED -> a row
    local sides=$1 s=$2 d="$work/$1-$2" pk=() bo=()
    mkdir -p "$d"
    [ "$GRAINS" -gt 0 ] && pk=(--grains "$GRAINS")
    [ "$sides" = membrane ] && bo=(--sides membrane --platen-friction 0.5)
    "$BIN/pack" --seed "$s" "${pk[@]}" | "$BIN/cement" |
        "$BIN/assemble" --model frictional --loading confined --confinement "$CONF" "${bo[@]}" >"$d/a.dem"
    local rc=0
    # shellcheck disable=SC2086
    /usr/bin/time -f '%U' -o "$d/t" "$BIN/load-step" --geometry updated --control displacement \
        --until-strain 0.03 --frames-every 50 ${LARGE_OPTS:-} --stats="$d/s" "$d/a.dem" >/dev/null \
        2>"$d/e" || rc=$?
    st() { awk -F'\t' -v k="$1" '$1==k{v=$2} END{print v == "" ? "-" : v}' "$d/s"; }
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$sides" "$s" "$rc" "$(cat "$d/t" | tail -1)" \
        "$(st events)" "$(st axial_stage_strain)" "$(st seconds_factor)" "$(st seconds_factor_share)" \
        "$(st factorizations)" "$(st lu_factorizations)" "$(st krylov_iterations)"
}
export -f one
runs=$OUT/large-$TAG-runs.tsv
printf 'sides\tseed\trc\tuser_s\tevents\taxial_strain\tseconds_factor\tfactor_share\tfactorizations\tlu_factorizations\tkrylov_iterations\n' >"$runs"
for b in $SIDES; do for s in $SEEDS; do echo "$b $s"; done; done |
    xargs -r -P "$JOBS" -L 1 bash -c 'one "$0" "$1"' | tee -a "$runs"
# per boundary: runs, exit 0 of them, user CPU median [min-max], median factor share
awk -F'\t' 'NR > 1 { n[$1]++; ok[$1] += $3 == 0; u[$1, n[$1]] = $4; f[$1, n[$1]] = $8 }
function med(a, b, k,   i, j, t, v) { for (i = 1; i <= k; i++) v[i] = a[b, i]
    for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) if (v[j] + 0 < v[i] + 0) { t = v[i]; v[i] = v[j]; v[j] = t }
    lo = v[1]; hi = v[k]; return k % 2 ? v[(k + 1) / 2] : (v[k / 2] + v[k / 2 + 1]) / 2 }
END { print "sides\truns\texit_0\tuser_s_median\tuser_s_min\tuser_s_max\tfactor_share_median"
    for (b in n) { m = med(u, b, n[b]); l = lo; h = hi; fs = med(f, b, n[b])
        printf "%s\t%d\t%d\t%.2f\t%.2f\t%.2f\t%s\n", b, n[b], ok[b], m, l, h, fs } }' "$runs" >"$OUT/large-$TAG.tsv"
column -t -s $'\t' "$OUT/large-$TAG.tsv"
