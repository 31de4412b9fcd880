# SPDX-License-Identifier: GPL-2.0-or-later
# Progress of the long runs under make (issue 35 item 3): the rules of
# biaxial-lab, the stress paths and size-effect pass load-step --progress
# PROGRESS (default 30 s) and write the stats with --stats=FILE, so the
# progress lines reach make's stderr and the stats file holds the stats
# alone; PROGRESS=0 passes nothing.  A real run with a progress line at
# every event: make's stderr has the lines, the stats file none.
. "$TESTS/lib.sh"
R=$PWD/res
M=(make -s --no-print-directory -C "$ROOT" BIN="$BIN" BUILD="$BUILD" RESULTS="$R" SEEDS=1)
lab=$R/biaxial-lab/seed-1
"${M[@]}" -n "$lab/loaded.dem" > lab.n 2>&1
check "make biaxial-lab: load-step runs with --progress 30" grep -q 'load-step .*--progress 30 ' lab.n
check "make biaxial-lab: its stats go to a file (--stats=FILE), not with stderr" \
    sh -c "grep -q -- '--stats=$lab/load-step.stats' lab.n && ! grep -q '2> $lab/load-step.stats' lab.n"
"${M[@]}" -n "$lab/loaded.dem" PROGRESS=0 > lab0.n 2>&1
check "PROGRESS=0: no --progress" sh -c "grep -q 'load-step ' lab0.n && ! grep -q -- '--progress' lab0.n"
"${M[@]}" -n "$lab/loaded.dem" PROGRESS=5 > lab5.n 2>&1
check "PROGRESS=5: --progress 5" grep -q 'load-step .*--progress 5 ' lab5.n
for t in stress-paths/confined/s1/seed-1/curve.tsv stress-paths/lab-path/seed-1/loaded.dem \
         size-effect/n400/biaxial/seed-1/curve.tsv; do
    "${M[@]}" -n "$R/$t" SIZES=400 > sp.n 2>&1
    check "$t: load-step runs with --progress 30" grep -q 'load-step .*--progress 30 ' sp.n
done
# the paper's biaxial runs are short: no progress option, their streams as before
"${M[@]}" -n "$R/biaxial/seed-1/loaded.dem" > bi.n 2>&1
check "make biaxial: load-step without --progress" sh -c "grep -q 'load-step ' bi.n && ! grep -q -- '--progress' bi.n"

# a real run, a progress line at every event (PROGRESS=1e-9)
"${M[@]}" "$lab/loaded.dem" PACK_OPTS="--grains 120" LAB_STRAIN=0.004 PROGRESS=1e-9 > run.out 2> run.err
rc=$?
check "make the laboratory's loaded stream (120 grains): exit 0 (exit $rc)" test $rc -eq 0
n=$(grep -c '^load-step: progress: event [0-9]* load factor .* peak .* at event [0-9]* axial strain .* seconds [0-9.]*' run.err)
ev=$(stat_of events "$lab/load-step.stats")
check "make's stderr has a progress line per event ($n lines, $ev events)" test "$n" -ge 1 -a "$n" -eq "$ev"
check "the stats file holds key TAB value lines only" \
    awk -F'\t' 'NF != 2 {bad=1} END {exit bad || NR < 5}' "$lab/load-step.stats"
check "the stream is complete" sh -c "'$BIN/dem-cat' --section events '$lab/loaded.dem' > /dev/null"
