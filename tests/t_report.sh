# SPDX-License-Identifier: GPL-2.0-or-later
# REPORT.md says what it shows, on results made here from
# the crack-stats tables of the fixture streams (pipelines/report.py, no
# make run): a column of a case this run did not make (report.py --earlier,
# as make paper LAB=no passes for biaxial-lab) carries the date of its run;
# the options table counts its settings; a cell whose quantity no seed has
# gets a verdict, not "n/a — n/a"; F11, F12, F10 at equal stress and the
# size-effect section say "not run (n/a)" when they were not run, and the
# date of their run when they were.
. "$TESTS/lib.sh"
# its python runs forked from one python with numpy imported (lib.sh, py)
py_serve numpy
CS="$BIN/crack-stats"
REP="$ROOT/pipelines/report.py"
cp "$FIXTURES/cracks_biaxial.dem" s1.dem
mk() { # mk CASE STREAM: results/CASE/seed-1 from the stream's crack-stats tables
    mkdir -p "res/$1/seed-1"
    "$CS" --out "res/$1/seed-1" --specimen-at 0 --stats="res/$1/seed-1/crack-stats.stats" "$2"
}
for c in biaxial biaxial-long biaxial-contact biaxial-lab; do mk $c s1.dem; done
# a quantity the laboratory seed does not have (no departure from linearity found)
awk -F'\t' -v OFS='\t' '$1=="onset_nonlinear"{$2=""} {print}' res/biaxial-lab/seed-1/crack-stats.stats > x.stats &&
    mv x.stats res/biaxial-lab/seed-1/crack-stats.stats
touch -d '2026-01-02 03:04 UTC' res/biaxial-lab/seed-1/curve.tsv
py "$REP" --earlier biaxial-lab res 2> rep.err
check "report.py --earlier biaxial-lab: exit 0, no messages" test $? -eq 0 -a ! -s rep.err
cp res/REPORT.md earlier.md
check "the laboratory column not remade by this run says the date of its run" \
    grep -q '| laboratory test (frictional, confined, membrane, rough platens, updated geometry) (an earlier run, 2026-01-02 03:04 UTC: not remade by this make) |' earlier.md
check "the columns of this run carry no date" test "$(grep -c 'an earlier run' earlier.md)" = 1
py "$REP" res
check "without --earlier: no column is marked earlier" sh -c "! grep -q 'earlier run' res/REPORT.md"
check "four columns: 'under four settings'" grep -q 'The same specimens (seeds) under four settings, one column each' res/REPORT.md
mk biaxial-frictional s1.dem
py "$REP" res
check "five columns: 'under five settings' (not 'up to four')" sh -c \
    "grep -q 'under five settings, one column each' res/REPORT.md && ! grep -q 'up to four' res/REPORT.md && grep -q '| --model frictional, run on | laboratory test' res/REPORT.md"
check "no cell 'n/a — n/a': a quantity no seed has is 'not measured in the seed'" sh -c \
    "! grep -q 'n/a — n/a' res/REPORT.md && grep -q 'n/a — not measured in the seed' res/REPORT.md"
check "F11, F12 and F10 at equal stress: not run (n/a)" sh -c \
    "grep -q '^| F11 | k decreases with pressure | not run (n/a) |' res/REPORT.md && grep -q '^| F12 | reduction counteracted | not run (n/a) |' res/REPORT.md &&
     grep -q '^| F10 at equal stress | weak > strong | not run (n/a) |' res/REPORT.md && grep -q 'lab-path\`, details in .*; not run):' res/REPORT.md"
check "the size-effect section: not run (n/a)" sh -c \
    "grep -q '^## The claims against the specimen size' res/REPORT.md && grep -q '^not run (n/a): \`make size-effect\`' res/REPORT.md"
# run: a stress-path case and a size-effect table, each dated
mk stress-paths/hydrostatic/medium s1.dem
touch -d '2026-02-03 04:05 UTC' res/stress-paths/hydrostatic/medium/seed-1/curve.tsv
mkdir -p res/size-effect
# a size-effect table of one size with report.py's columns (no seed measured)
py - "$ROOT/pipelines" > res/size-effect/size-effect.tsv <<'PY'
import sys
sys.path.insert(0, sys.argv[1])
import report
keys = sorted({k for k, *_ in report.SIZE_METRICS} | {k for k, *_ in report.SIZE_CLAIMS})
cols = ["grains", "grains_actual", "seeds", "f7_ensemble_ratio", "f8_ensemble_ratio"] + \
       [k + x for k in keys for x in ("_mean", "_sd", "_n")]
print("\t".join(cols))
print("\t".join(["300", "301", "1", "nan", "nan"] + ["nan", "nan", "0"] * len(keys)))
PY
touch -d '2026-03-04 05:06 UTC' res/size-effect/size-effect.tsv
py "$REP" res 2> rep2.err
check "with a stress path and a size-effect table: exit 0" test $? -eq 0
check "the stress paths say the date of their run" grep -q 'from their run of 2026-02-03 04:05 UTC, not remade by make paper' res/REPORT.md
check "F11 from that run (not 'not run')" sh -c "grep -q '^| F11 near-hydrostatic loading' res/REPORT.md && ! grep -q '^| F11 | k decreases with pressure | not run' res/REPORT.md"
check "the size-effect section says the date of its run" grep -q '^From the run of 2026-03-04 05:06 UTC (`make size-effect`' res/REPORT.md
expect_fail 2 "usage: report.py" py "$REP" --earlier
# make paper passes --earlier biaxial-lab under LAB=no only
M=(make -s --no-print-directory -C "$ROOT" BIN="$BIN" BUILD="$BUILD" RESULTS="$PWD/mres" SEEDS=1)
"${M[@]}" -n "$PWD/mres/REPORT.md" LAB=no > no.n 2>&1
"${M[@]}" -n "$PWD/mres/REPORT.md" > yes.n 2>&1
check "make paper LAB=no: report.py --earlier biaxial-lab; LAB=yes: without" sh -c \
    "grep -q 'report.py --earlier biaxial-lab $PWD/mres$' no.n && grep -q 'report.py  *$PWD/mres$' yes.n && ! grep -q -- '--earlier' yes.n"
# a run that stopped short of its stop rule (pipelines/kept.sh's stopped.txt)
echo "stopped at 1.12 % of 3 %: equilibrium not restored" > res/biaxial-lab/seed-1/stopped.txt
py "$REP" res
check "a seed that stopped short: its column says where it stopped, beside its numbers" \
    grep -q 'updated geometry) (seed 1 stopped at 1.12 % of 3 %: equilibrium not restored: its numbers are of the run so far) |' res/REPORT.md
check "... and only that column" test "$(grep -o 'seed 1 stopped at 1.12' res/REPORT.md | wc -l)" = 1
