#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Benchmark of the mechanics: the paper-size biaxial runs to 50 %
# of the peak after the peak, and the per-event cost (update, solve,
# search, refactorization) against one solve and against --exact, from
# 1 000 to 100 000 grains.  Usage: pipelines/bench-mech.sh [MAX_GRAINS]
# (default 100000).  Prints a table on stdout; results in docs/PERFORMANCE.md.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
MAX=${1:-100000}
T=$(mktemp -d "${TMPDIR:-/tmp}/bench-mech.XXXXXX")
trap 'rm -rf "$T"' EXIT
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }

echo "# paper-size biaxial runs to 50% post-peak (load-step wall time, s)"
printf '%-22s %8s %8s %12s %12s %12s\n' specimen grains events binary,frames text,frames frames-off
for spec in "default:--seed 1" "1100 grains:--grains 1100 --seed 1"; do
    name=${spec%%:*}; args=${spec#*:}
    # shellcheck disable=SC2086
    "$BIN/pack" $args | "$BIN/cement" | "$BIN/assemble" >"$T/a.dem"
    "$BIN/load-step" --stats --format binary --until-post-peak 0.5 "$T/a.dem" >/dev/null 2>"$T/s.txt"
    "$BIN/load-step" --stats --until-post-peak 0.5 "$T/a.dem" >/dev/null 2>"$T/t.txt"
    "$BIN/load-step" --stats --frames-every 0 --until-post-peak 0.5 "$T/a.dem" >/dev/null 2>"$T/f.txt"
    printf '%-22s %8s %8s %12.3f %12.3f %12.3f\n' "$name" "$(awk '/^section grains/{print $3}' "$T/a.dem")" \
        "$(stat_of events "$T/s.txt")" "$(stat_of seconds "$T/s.txt")" "$(stat_of seconds "$T/t.txt")" \
        "$(stat_of seconds "$T/f.txt")"
done

echo
echo "# per-event cost, ms (100 events, frames off; exact = one refactorization + solve)"
printf '%8s %8s %8s %8s %8s %8s %8s %10s %8s %8s\n' grains dofs update solve search other \
    event factor exact/event ev/solve
for n in 1000 10000 100000; do
    [ "$n" -le "$MAX" ] || continue
    "$BIN/pack" --grains "$n" --seed 1 --format binary | "$BIN/cement" | "$BIN/assemble" >"$T/a.dem"
    "$BIN/load-step" --events 100 --frames-every 0 --stats "$T/a.dem" >/dev/null 2>"$T/s.txt"
    ev=$(stat_of events "$T/s.txt")
    awk -F'\t' -v ev="$ev" -v n="$n" '
        {s[$1]=$2}
        END{
            loop = s["seconds"] - s["seconds_build"]
            up = 1000*s["seconds_update"]/ev; so = 1000*s["seconds_solve"]/(ev + s["status_iterations"])
            se = 1000*s["seconds_search"]/ev; e = 1000*loop/ev
            fa = 1000*s["seconds_factor"]   # the first factorization (pins included)
            other = e - up - 1000*s["seconds_solve"]/ev - se
            printf "%8d %8d %8.2f %8.2f %8.2f %8.2f %8.2f %8.1f %10.1f %8.2f\n", n, s["dofs"], up, so, se, other, e, fa, (fa + so)/e, e/so
        }' "$T/s.txt"
done

echo
echo "# fill-reducing ordering (50 events, frames off, binary): analysis and first"
echo "# factorization (s), nnz(L) and LL' flops of the analysis, solve per event (ms)"
printf '%8s %8s %8s %10s %10s %8s %8s %10s %10s\n' grains ordering chosen nnz_L flops \
    analyze factor solve_ms event_ms
for n in 10000 100000; do
    [ "$n" -le "$MAX" ] || continue
    "$BIN/pack" --grains "$n" --seed 1 --format binary | "$BIN/cement" | "$BIN/assemble" >"$T/a.dem"
    for ord in amd metis default; do
        "$BIN/load-step" --events 50 --frames-every 0 --format binary --ordering "$ord" --stats \
            "$T/a.dem" >/dev/null 2>"$T/s.txt"
        awk -F'\t' -v n="$n" -v ord="$ord" '
            {s[$1]=$2}
            END{
                so = 1000*s["seconds_solve"]/(s["events"] + s["status_iterations"])
                e = 1000*(s["seconds"] - s["seconds_build"])/s["events"]
                printf "%8d %8s %8s %10.4g %10.4g %8.3f %8.3f %10.2f %10.2f\n", n, ord, s["ordering"], s["factor_nnz"], s["factor_flops"], s["seconds_analyze"], s["seconds_first_factor"], so, e
            }' "$T/s.txt"
    done
done

echo
echo "# non-proportional loading: an event of a confined run at S = 0.5 (two"
echo "# right-hand sides, u_c + lambda u, on one factor) against an event of the proportional"
echo "# biaxial run of the same specimen, ms (150 events, frames off, binary; contact events"
echo "# included: each a solve and a search of its own), with the confined run's solves and"
echo "# searches per event and the ms of each against the proportional run's"
printf '%8s %12s %12s %8s %8s %10s %10s %10s %10s\n' grains proportional confined ratio contact \
    solves/ev searches/ev solve_ratio search_ratio
for n in 10000 100000; do
    [ "$n" -le "$MAX" ] || continue
    "$BIN/pack" --grains "$n" --seed 1 --format binary | "$BIN/cement" >"$T/c.dem"
    "$BIN/assemble" --format binary "$T/c.dem" >"$T/a.dem"
    "$BIN/assemble" --format binary --loading confined --confinement 0.5 "$T/c.dem" >"$T/b.dem"
    "$BIN/load-step" --events 150 --frames-every 0 --format binary --stats "$T/a.dem" >/dev/null 2>"$T/p.txt"
    "$BIN/load-step" --events 150 --frames-every 0 --format binary --stats "$T/b.dem" >/dev/null 2>"$T/q.txt"
    awk -F'\t' -v n="$n" '
        FNR == 1 {f++}
        {s[f, $1] = $2}
        END{
            for (i = 1; i <= 2; i++) {
                ev[i] = 1000*(s[i, "seconds"] - s[i, "seconds_build"])/s[i, "events"]
                # solves: one per restart and per status iteration, one per contact event
                ns[i] = s[i, "batches"] + s[i, "status_iterations"] + s[i, "contact"]
                so[i] = 1000*s[i, "seconds_solve"]/ns[i]
                se[i] = 1000*s[i, "seconds_search"]/(s[i, "batches"] + s[i, "contact"])
            }
            printf "%8d %12.3f %12.3f %8.2f %8d %10.2f %10.2f %10.2f %10.2f\n", n, ev[1], ev[2], ev[2]/ev[1],
                s[2, "contact"], ns[2]/s[2, "events"], (s[2, "batches"] + s[2, "contact"])/s[2, "events"],
                so[2]/so[1], se[2]/se[1]
        }' "$T/p.txt" "$T/q.txt"
done
