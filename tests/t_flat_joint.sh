# SPDX-License-Identifier: GPL-2.0-or-later
# The flat-joint model (assemble --model flat-joint; docs/MODEL-flat-joint.md):
# the default stream is unchanged; the model's header keys and element rows
# (joint, offset); bad values of every new option exit 2 with a message and
# empty stdout, bad header keys and element rows exit 1; the frozen
# geometry's non-proportional loading refuses it (exit 2); 300 events with
# --check and update / downdate against --exact; load-step's partial failures
# are crack-stats' partial cracks; assembling again joins and splits the
# elements; the updated geometry under every control and the laboratory's
# boundaries (equilibrium, partial failures = partial cracks, reruns
# byte-identical); the rolling limit's option, key and refusals; flow runs
# on the joints; a material file names the model and its
# joint_elements (or bending, for the other models), bad values exit 1.
. "$TESTS/lib.sh"
events() { awk '/^section /{f=($2=="events"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f' "$1"; }
nohist() { grep -v '^history ' "$1"; }

"$BIN/pack" --width 5 --height 10 --seed 3 | "$BIN/cement" >sp.dem
"$BIN/assemble" sp.dem >paper.dem
"$BIN/assemble" --model flat-joint sp.dem >fj.dem
"$BIN/assemble" --model flat-joint --joint-elements 2 sp.dem >fj2.dem

# 1. the keys and the element rows
check "paper: no material_joint_elements key, no joint column" \
    sh -c '! grep -q "^material_joint_elements" paper.dem &&
           ! awk "/^section bonds/{getline; print; exit}" paper.dem | grep -qw joint'
check "flat-joint: material_model flat-joint, material_joint_elements 4 (the default)" \
    sh -c 'grep -q "^material_model flat-joint$" fj.dem && grep -q "^material_joint_elements 4$" fj.dem'
check "flat-joint: no shear teeth key (an element fails once)" sh -c '! grep -q "^material_shear_teeth" fj.dem'
check "flat-joint: the bonds section has the columns joint and offset" \
    sh -c 'awk "/^section bonds/{getline; print; exit}" fj.dem | grep -q "joint	offset$"'
ngg=$(section_rows bonds paper.dem | awk -F'\t' '$3>=0' | wc -l)
nwall=$(section_rows bonds paper.dem | awk -F'\t' '$3<0' | wc -l)
check "flat-joint: 4 rows per grain-grain bond, one per platen bond ($ngg, $nwall)" \
    test "$(section_count fj.dem bonds)" -eq $((4 * ngg + nwall))
check "--joint-elements 2: 2 rows per grain-grain bond" \
    test "$(section_count fj2.dem bonds)" -eq $((2 * ngg + nwall))
w1=$(section_rows bonds paper.dem | awk -F'\t' '$3>=0{print $4; exit}')
w4=$(section_rows bonds fj.dem | awk -F'\t' '$3>=0{print $4; exit}')
check "flat-joint: an element is W / 4 wide ($w4, W $w1)" close_rel "$w4" "$(awk -v w=$w1 'BEGIN{printf "%.17g", w/4}')" 1e-15
off=$(section_rows bonds fj.dem | awk -F'\t' '$3>=0{print $8; exit}')
check "flat-joint: the first element at -3 W / 8 ($off)" close_rel "$off" "$(awk -v w=$w1 'BEGIN{printf "%.17g", -3*w/8}')" 1e-12

# 2. assembling again: back to the paper's bonds, or the same elements
"$BIN/assemble" --model paper fj.dem >back.dem
nohist paper.dem >a.nh; nohist back.dem >b.nh
check "assemble --model paper on a flat-joint stream: the paper's stream again (history aside)" \
    cmp -s a.nh b.nh
"$BIN/assemble" --model flat-joint fj.dem >again.dem
nohist fj.dem >c.nh; nohist again.dem >d.nh
check "assemble --model flat-joint again: the same stream (history aside)" cmp -s c.nh d.nh
check "... and not the paper's (the comparison can fail)" sh -c '! cmp -s a.nh c.nh'

# 3. usage errors (exit 2, message, empty stdout) and bad header keys / rows (exit 1)
expect_fail 2 "joint-elements" "$BIN/assemble" --model flat-joint --joint-elements 1 sp.dem
expect_fail 2 "joint-elements" "$BIN/assemble" --model flat-joint --joint-elements 65 sp.dem
expect_fail 2 "joint-elements" "$BIN/assemble" --model flat-joint --joint-elements 2.5 sp.dem
expect_fail 2 "joint-elements" "$BIN/assemble" --model flat-joint --joint-elements abc sp.dem
expect_fail 2 "--joint-elements needs --model flat-joint" "$BIN/assemble" --joint-elements 4 sp.dem
expect_fail 2 "--joint-elements needs --model flat-joint" \
    "$BIN/assemble" --model frictional --joint-elements 4 sp.dem
expect_fail 2 "--shear-teeth is the frictional model's" \
    "$BIN/assemble" --model flat-joint --shear-teeth 2 sp.dem
expect_fail 2 "--bending is not for --model flat-joint" "$BIN/assemble" --model flat-joint --bending 1 sp.dem
expect_fail 2 "--contact is the paper model's option" "$BIN/assemble" --model flat-joint --contact sp.dem
expect_fail 2 "friction" "$BIN/assemble" --model flat-joint --friction -1 sp.dem
sed 's/^material_joint_elements 4$/material_joint_elements 1/' fj.dem >bad1.dem
expect_fail 1 "bad material header: the joint elements must be in [2, 64]" "$BIN/load-step" bad1.dem
grep -v '^material_joint_elements' fj.dem >bad2.dem
expect_fail 1 "material_joint_elements" "$BIN/load-step" bad2.dem
awk 'BEGIN{OFS="\t"} /^section bonds/{s=1; h=0; print; next} s&&h<2{h++; print; next}
     s&&$1==1{$7=5} /^section /&&!/bonds/{s=0} {print}' fj.dem >bad3.dem
expect_fail 1 "out of order" "$BIN/load-step" bad3.dem
# the frozen geometry: its proportional loop only (docs/MODEL-flat-joint.md)
"$BIN/assemble" --model flat-joint --loading confined --confinement 2 sp.dem >fjc.dem
expect_fail 2 "runs under proportional loading only" "$BIN/load-step" fjc.dem
printf 'kind\tuntil\ttarget\naxial\tnone\t-\n' >ax.tsv
expect_fail 2 "runs under proportional loading only" "$BIN/load-step" --path ax.tsv fj.dem

# 4. 300 events with --check; update / downdate = --exact
"$BIN/load-step" --check --events 300 --frames-every 0 --stats fj.dem >fj.run 2>fj.st
rc=$?
check "flat-joint: 300 events with --check, exit 0 ($rc)" test $rc -eq 0 -a "$(stat_of events fj.st)" -eq 300
imb=$(stat_of max_imbalance fj.st); res=$(stat_of max_residual fj.st)
check "flat-joint: equilibrium at every event ($imb <= 1e-9)" awk -v v="$imb" 'BEGIN{exit !(v <= 1e-9)}'
check "flat-joint: residual at every event ($res <= 1e-10)" awk -v v="$res" 'BEGIN{exit !(v <= 1e-10)}'
check "flat-joint: stability checked by default ($(stat_of stability_checks fj.st) checks)" \
    test "$(stat_of stability_checks fj.st)" -gt 0
pf=$(stat_of partial_failures fj.st); jf=$(stat_of joint_failures fj.st)
nb=$(events fj.run | awk -F'\t' '$9==1||$9==2' | wc -l)
check "flat-joint: partial $pf + joint $jf failures = the $nb element events, both > 0" \
    test "$pf" -gt 0 -a "$jf" -gt 0 -a $((pf + jf)) -eq "$nb"
"$BIN/load-step" --check --events 300 --frames-every 0 --exact fj.dem >fjx.run
check "flat-joint: update/downdate = --exact (same elements and modes)" \
    test "$(events fj.run | cut -f1,8,9 | md5sum)" = "$(events fjx.run | cut -f1,8,9 | md5sum)"
worst=$(paste <(events fj.run) <(events fjx.run) | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "flat-joint: update vs exact load factors ($worst <= 1e-8)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'
"$BIN/load-step" --events 300 --frames-every 0 paper.dem >pp.run
check "flat-joint: its events are not the paper's (the comparison can fail)" \
    test "$(events fj.run | cut -f1,8,9 | md5sum)" != "$(events pp.run | cut -f1,8,9 | md5sum)"

# 5. crack-stats: the partial cracks are load-step's partial failures
"$BIN/crack-stats" --stats fj.run >/dev/null 2>cs.st
check "crack-stats: partial_cracks = partial_failures ($(stat_of partial_cracks cs.st) = $pf)" \
    test "$(stat_of partial_cracks cs.st)" = "$pf"
check "crack-stats: joint_cracks = joint_failures ($(stat_of joint_cracks cs.st) = $jf)" \
    test "$(stat_of joint_cracks cs.st)" = "$jf"
check "crack-stats: joints = the cement bonds ($(stat_of joints cs.st))" \
    test "$(stat_of joints cs.st)" -eq $((ngg + nwall))
"$BIN/crack-stats" --stats pp.run >/dev/null 2>csp.st
check "crack-stats: no joint keys for the paper's model" test -z "$(stat_of partial_cracks csp.st)"

# 5b. the updated geometry (docs/MODEL-flat-joint.md, "On the updated
# geometry"): every control and boundary runs the model; every restoration
# reaches the equilibrium tolerance (the recorded states), none unsettled;
# partial failures are crack-stats' partial cracks; a rerun is byte-identical
"$BIN/assemble" --model flat-joint --loading confined --confinement 2 --sides membrane \
    --platen-friction 0.5 sp.dem >fjlab.dem
upd() { # NAME STREAM load-step-options...
    local n=$1 f=$2; shift 2
    "$BIN/load-step" --geometry updated --frames-every 10 --stats="$n.st" "$@" "$f" >"$n.run" 2>"$n.err"
    echo $? >"$n.rc"
}
upd up fj.dem --events 120
upd upc fjc.dem --events 120
upd upd fjc.dem --control displacement --until-strain 0.004
upd upl fjlab.dem --control displacement --until-strain 0.004
for n in up upc upd upl; do
    r=$(stat_of max_equilibrium_residual $n.st); u=$(stat_of unsettled $n.st)
    pf=$(stat_of partial_failures $n.st); jf=$(stat_of joint_failures $n.st)
    nb=$(events $n.run | awk -F'\t' '$9==1||$9==2' | wc -l)
    check "updated $n: exit 0 ($(cat $n.rc)), $(stat_of events $n.st) events, every restoration to 1e-10 ($r), none unsettled ($u)" \
        awk -v rc="$(cat $n.rc)" -v r="$r" -v u="$u" 'BEGIN{exit !(rc == 0 && r <= 1e-10 && u == 0)}'
    check "updated $n: partial $pf + joint $jf failures = the $nb element events, partial > 0" \
        test "$pf" -gt 0 -a $((pf + jf)) -eq "$nb"
    "$BIN/crack-stats" --band-trials 0 --stats $n.run >/dev/null 2>$n.cs
    check "updated $n: crack-stats partial_cracks $(stat_of partial_cracks $n.cs) = partial_failures $pf, joint_cracks = joint_failures" \
        test "$(stat_of partial_cracks $n.cs)" = "$pf" -a "$(stat_of joint_cracks $n.cs)" = "$jf"
done
check "updated, displacement control: to 0.4 % strain (stop $(stat_of stop upd.st), $(stat_of stop upl.st))" \
    test "$(stat_of stop upd.st)" = strain -a "$(stat_of stop upl.st)" = strain
check "updated, laboratory boundaries: the platen contacts are frictional ($(stat_of platen_contacts upl.st))" \
    test "$(stat_of platen_contacts upl.st)" -gt 0
mkdir rerun && (cd rerun && upd up ../fj.dem --events 120)
nohist up.run >k.nh; nohist rerun/up.run >l.nh
check "updated: a rerun is byte-identical (the history line names the input's path)" cmp -s k.nh l.nh
check "updated: the frozen geometry's events differ (the comparison can fail)" \
    test "$(events up.run | cut -f1,8,9 | md5sum)" != "$(events fj.run | head -120 | cut -f1,8,9 | md5sum)"
fz=$(events fj.run | head -1 | cut -f2); uz=$(events up.run | head -1 | cut -f2)
check "updated: the first event's load factor is the frozen geometry's to 1e-6 ($uz, $fz)" \
    close_rel "$uz" "$fz" 1e-6

# 5c. the rolling limit of the contacts that form (assemble --rolling-friction)
"$BIN/assemble" --model flat-joint --rolling-friction 0.1 sp.dem >fjr.dem
check "--rolling-friction 0.1: header key material_rolling_friction 0.1" \
    grep -q "^material_rolling_friction 0.1$" fjr.dem
check "no --rolling-friction: no key" sh -c '! grep -q "^material_rolling_friction" fj.dem'
"$BIN/assemble" --model flat-joint --rolling-friction 0 sp.dem >fjr0.dem
nohist fj.dem >i.nh; nohist fjr0.dem >j.nh
check "--rolling-friction 0 (the default): the stream without it (history aside)" cmp -s i.nh j.nh
expect_fail 2 "rolling-friction" "$BIN/assemble" --model flat-joint --rolling-friction -0.1 sp.dem
expect_fail 2 "rolling-friction" "$BIN/assemble" --model flat-joint --rolling-friction 1.5 sp.dem
expect_fail 2 "rolling-friction" "$BIN/assemble" --model flat-joint --rolling-friction abc sp.dem
expect_fail 2 "rolling-friction" "$BIN/assemble" --model flat-joint --rolling-friction nan sp.dem
expect_fail 2 "--rolling-friction needs --model frictional or flat-joint" \
    "$BIN/assemble" --rolling-friction 0.1 sp.dem
expect_fail 2 "a stream assembled with --rolling-friction runs on --geometry updated only" \
    "$BIN/load-step" fjr.dem
"$BIN/assemble" --model frictional --rolling-friction 0.1 sp.dem >frr.dem
expect_fail 2 "--solver explicit does not run a stream assembled with --rolling-friction" \
    "$BIN/load-step" --geometry updated --solver explicit --control displacement --until-strain 0.001 frr.dem
expect_fail 2 "--solver explicit does not run a stream assembled with --model flat-joint (its steps drive the top platen at --explicit-rate on the updated geometry's springs; no force-controlled ramp, stress path, stability check, bending springs, flat-joint elements" \
    "$BIN/load-step" --geometry updated --solver explicit --control displacement --until-strain 0.001 fj.dem
sed 's/^material_rolling_friction 0.1$/material_rolling_friction 2/' fjr.dem >badr.dem
expect_fail 1 "the rolling friction must be in [0, 1]" "$BIN/load-step" --geometry updated badr.dem
sed 's/^material_rolling_friction 0.1$/material_rolling_friction x/' fjr.dem >badr2.dem
expect_fail 1 "material_rolling_friction" "$BIN/load-step" --geometry updated badr2.dem
"$BIN/load-step" --geometry updated --events 120 --frames-every 0 --stats=upr.st fjr.dem >upr.run 2>upr.err
check "--rolling-friction on the updated geometry: exit 0 ($?), $(stat_of events upr.st) events" \
    test "$(stat_of events upr.st)" -eq 120

# 6. flow: the pore network of the joints, the paper's conduits
"$BIN/load-step" --events 60 --frames-every 20 fj.dem 2>/dev/null | "$BIN/flow" --stats >fjf.dem 2>fjf.st
rc=$?
"$BIN/load-step" --events 0 --frames-every 20 paper.dem 2>/dev/null | "$BIN/flow" --stats >ppf.dem 2>ppf.st
check "flow on a flat-joint run: exit 0 ($rc), a conduit per interface as the paper's" \
    test $rc -eq 0 -a "$(stat_of conduits fjf.st)" = "$(stat_of conduits ppf.st)"

# 7. a material file names the model
printf 'demrock-material 1\nmodel flat-joint\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' >fj.mat
"$BIN/assemble" --material fj.mat sp.dem >fjm.dem
check "--material with model flat-joint: a flat-joint stream of 4 elements" \
    sh -c 'grep -q "^material_model flat-joint$" fjm.dem && grep -q "^material_joint_elements 4$" fjm.dem'
expect_fail 2 "calibrated for model flat-joint" "$BIN/assemble" --material fj.mat --model paper sp.dem
printf 'demrock-material 1\nmodel flat-joint\njoint_elements 2\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' >fj2.mat
"$BIN/assemble" --material fj2.mat sp.dem >fjm2.dem
nohist fj2.dem >e.nh; nohist fjm2.dem >f.nh
check "--material with joint_elements 2: the stream of --joint-elements 2 (history aside)" cmp -s e.nh f.nh
expect_fail 2 "sets joint_elements: not with --joint-elements" \
    "$BIN/assemble" --material fj2.mat --joint-elements 4 sp.dem
printf 'demrock-material 1\nbending 1\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' >b1.mat
"$BIN/assemble" --material b1.mat sp.dem >b1.dem
"$BIN/assemble" --bending 1 sp.dem >b1o.dem
nohist b1.dem >g.nh; nohist b1o.dem >h.nh
check "--material with bending 1: the stream of --bending 1 (history aside)" cmp -s g.nh h.nh
for bad in "joint_elements 1" "joint_elements 65" "joint_elements 2.5" "joint_elements x" "bending 0" \
           "bending -1" "bending 2e6"; do
    printf 'demrock-material 1\nmodel flat-joint\n%s\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' "$bad" >bad.mat
    [ "${bad%% *}" = bending ] && sed -i 's/^model flat-joint$/model paper/' bad.mat
    expect_fail 1 "${bad%% *} must be" "$BIN/assemble" --material bad.mat sp.dem
done
printf 'demrock-material 1\njoint_elements 4\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' >bad.mat
expect_fail 1 "joint_elements needs the line model flat-joint" "$BIN/assemble" --material bad.mat sp.dem
printf 'demrock-material 1\nmodel flat-joint\nbending 1\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' >bad.mat
expect_fail 1 "bending is not for model flat-joint" "$BIN/assemble" --material bad.mat sp.dem
