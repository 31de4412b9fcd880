# SPDX-License-Identifier: GPL-2.0-or-later
# A specimen that collapses (load-step exit 3) still flows through the
# rest of the pipeline: every event is kept, and flow writes no
# permeability row for a frame whose platens have passed each other
# (fixtures/regress-load-step-collapse.dem: 6 grains, found by the
# hardening tests).
. "$TESTS/lib.sh"
"$BIN/load-step" "$FIXTURES/regress-load-step-collapse.dem" > loaded.dem 2> ls.err
check "load-step on the 6-grain specimen exits 3 (collapse)" test $? -eq 3
check "the collapse is explained" grep -q "can no longer carry load\|collapse\|no load-bearing path" ls.err
check "the events up to the collapse are written" sh -c "test \$('$BIN/dem-cat' --section events loaded.dem | wc -l) -ge 2"
"$BIN/flow" loaded.dem > flowed.dem 2> flow.err
check "flow accepts the collapsed stream (exit 0)" test $? -eq 0
check "flow names the collapsed frame" grep -q "frame 7: deformed box .* is not positive (the specimen has collapsed)" flow.err
nf=$("$BIN/dem-cat" --section frames flowed.dem | tail -n +2 | wc -l)
np=$("$BIN/dem-cat" --section permeability flowed.dem | tail -n +2 | wc -l)
check "one permeability row fewer than frames ($np of $nf)" test "$np" -eq $((nf - 1))
check "no permeability row for frame 7" sh -c "! '$BIN/dem-cat' --section permeability flowed.dem | awk -F'\t' 'NR>1 && \$1==7' | grep -q ."
mkdir -p st
"$BIN/crack-stats" --out st flowed.dem 2> cs.err
check "crack-stats reads the collapsed stream" test $? -eq 0 -a -s st/curve.tsv
