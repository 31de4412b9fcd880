# SPDX-License-Identifier: GPL-2.0-or-later
# Bond rotational resistance (assemble --bending F; docs/MODEL-bending.md
# "Bond rotational resistance"): the default stream has no material_bending
# key and is byte-identical to --bending 0; bad values exit 2 with a message
# and empty stdout, a bad header key exits 1; with bending on, 300 events of
# the frictional model hold equilibrium (--check, moments included) and
# update / downdate match --exact (load factors to 1e-8); bending changes
# the run (the comparison can fail).
. "$TESTS/lib.sh"
events() { awk '/^section /{f=($2=="events"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f' "$1"; }
nohist() { grep -v '^history ' "$1"; }

"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" >sp.dem
"$BIN/assemble" sp.dem >paper.dem
"$BIN/assemble" --bending 0 sp.dem >paper0.dem
"$BIN/assemble" --model frictional --bending 1 sp.dem >frb.dem
"$BIN/assemble" --model frictional sp.dem >fr.dem

# 1. default unchanged; the header key only when on
nohist paper.dem >a.nh; nohist paper0.dem >b.nh
check "--bending 0 is the default stream (history line aside)" cmp -s a.nh b.nh
check "default: no material_bending key" sh -c '! grep -q "^material_bending" paper.dem'
check "--bending 1: key material_bending 1" grep -q '^material_bending 1$' frb.dem

# 2. usage errors and a bad header key
expect_fail 2 "bending" "$BIN/assemble" --bending -1 sp.dem
expect_fail 2 "bending" "$BIN/assemble" --bending 2e6 sp.dem
expect_fail 2 "bending" "$BIN/assemble" --bending nan sp.dem
expect_fail 2 "bending" "$BIN/assemble" --bending abc sp.dem
expect_fail 2 "bending" "$BIN/assemble" --bending sp.dem
sed 's/^material_bending 1$/material_bending -3/' frb.dem >bad1.dem
expect_fail 1 "bending factor must be in [0, 1e6]" "$BIN/load-step" bad1.dem

# 3. 300 events with --check; update / downdate = --exact
"$BIN/load-step" --check --events 300 --frames-every 0 --stats frb.dem >frb.run 2>frb.st
rc=$?
check "bending: 300 events with --check, exit 0 ($rc)" test $rc -eq 0 -a "$(stat_of events frb.st)" -eq 300
imb=$(stat_of max_imbalance frb.st); res=$(stat_of max_residual frb.st)
check "bending: equilibrium at every event, moments included ($imb <= 1e-9)" awk -v v="$imb" 'BEGIN{exit !(v <= 1e-9)}'
check "bending: residual at every event ($res <= 1e-10)" awk -v v="$res" 'BEGIN{exit !(v <= 1e-10)}'
nb=$(stat_of bending_failures frb.st)
check "bending: stat bending_failures counts failures reached by the bending criterion ($nb > 0)" \
    test -n "$nb" -a "${nb:-0}" -gt 0
"$BIN/load-step" --check --events 300 --frames-every 0 --exact frb.dem >frbx.run
check "bending: update/downdate = --exact (same elements and modes)" \
    test "$(events frb.run | cut -f1,8,9 | md5sum)" = "$(events frbx.run | cut -f1,8,9 | md5sum)"
worst=$(paste <(events frb.run) <(events frbx.run) | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "bending: update vs exact load factors ($worst <= 1e-8)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'
"$BIN/load-step" --events 300 --frames-every 0 fr.dem >fr.run
check "bending changes the events (the comparison can fail)" \
    test "$(events fr.run | md5sum)" != "$(events frb.run | md5sum)"
# the paper's model with bending: the first load factor is not lower (the
# rotational spring stiffens) -- only checked to run with --check
"$BIN/assemble" --bending 1 sp.dem >pb.dem
"$BIN/load-step" --check --events 100 --frames-every 0 --stats pb.dem >pb.run 2>pb.st
rc=$?
check "paper + bending: 100 events with --check, exit 0 ($rc)" test $rc -eq 0
"$BIN/load-step" --events 20 --frames-every 0 --stats paper.dem >p.run 2>p.st
check "default: no bending_failures stat" test -z "$(stat_of bending_failures p.st)"
