# SPDX-License-Identifier: GPL-2.0-or-later
# calibrate's outputs and small usage rules (issue 28 items 9, 16): --out
# tables and the --material, --rock-out files appear together when the run
# succeeds and leave nothing behind on SIGINT or SIGTERM; --out makes its
# folder; --seeds refuses a seed given twice; --grains too small for a
# specimen says calibrate's remedy, not pack's --density; assemble --ratio
# only with the biaxial loading.
. "$TESTS/lib.sh"
C="$BIN/calibrate"
printf 'demrock-material 1\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' >t2.txt
cp "$FIXTURES/rocks/castlegate.rock" cg.rock

# item 9: a signal while the tables are open (the test hook raises SIGINT
# after the N-th temporary is registered), then SIGTERM from outside
for n in 1 2; do
    rm -rf o && mkdir o
    DEM_TEST_SIGNAL_AFTER_TMP=$n "$C" cg.rock --grains 300 --seeds 1 --out o --material m.txt >o.out 2>o.err
    rc=$?
    check "SIGINT after temporary $n: exit 130, no file in --out, no material file (left: $(ls -A o | tr '\n' ' '))" \
        test "$rc" = 130 -a -z "$(ls -A o)" -a ! -e m.txt -a ! -e m.txt.tmp
done
rm -rf o && mkdir o
"$C" cg.rock --grains 300 --seeds 1-8 --out o --material m.txt >o.out 2>o.err &
pid=$!
for i in $(seq 100); do [ -e o/curves.tsv.tmp ] && break; sleep 0.05; done
kill -TERM $pid; wait $pid; rc=$?
check "SIGTERM during the search: exit 143, no .tmp left (left: $(ls -A o | tr '\n' ' '))" \
    test "$rc" = 143 -a -z "$(ls -A o)" -a ! -e m.txt.tmp
"$C" cg.rock --grains 300 --seeds 1 --out o --material m.txt >o.out
check "a complete run: every table and the material file, no .tmp" \
    sh -c 'test -s o/curves.tsv -a -s o/search.tsv -a -s o/seeds.tsv -a -s o/achieved.tsv -a -s m.txt && ! ls -a o | grep -q "\.tmp$"'

# item 16: --out makes its folder (with parents)
"$C" --predict t2.txt --grains 300 --seeds 1 --out new/sub >p.out
check "--out new/sub: made, the tables in it" test -s new/sub/seeds.tsv -a -s new/sub/curves.tsv
: >afile
expect_fail 1 "--out afile: not a folder" "$C" --predict t2.txt --grains 300 --seeds 1 --out afile
expect_fail 1 "--out afile/x: cannot make afile/x" "$C" --predict t2.txt --grains 300 --seeds 1 --out afile/x
# item 16: a seed twice is one specimen counted twice
expect_fail 2 "--seeds '1,1': seed 1 given twice" "$C" --predict t2.txt --seeds 1,1
expect_fail 2 "--seeds '1-3,2': seed 2 given twice" "$C" --predict t2.txt --seeds 1-3,2
# item 16: too few grains: calibrate's remedy
"$C" --predict t2.txt --grains 5 --seeds 1 >g.out 2>g.err
check "--grains 5: exit 1, 'give more --grains', no --density advice" \
    sh -c "test $? -eq 1 && grep -q 'calibrate has no --density): give more --grains' g.err && ! grep -q 'lower --density' g.err"
# item 16: --ratio means something for biaxial loading only
for l in hydrostatic confined uniaxial-axial uniaxial-lateral; do
    expect_fail 2 "--ratio is the biaxial loading's (axial over lateral stress): not with --loading $l" \
        "$BIN/assemble" --loading $l --ratio 2 "$FIXTURES/cement_small.dem"
done
check "assemble --loading biaxial --ratio 2: accepted" \
    sh -c '"$0" --ratio 2 "$1" >/dev/null' "$BIN/assemble" "$FIXTURES/cement_small.dem"
