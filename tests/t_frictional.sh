# SPDX-License-Identifier: GPL-2.0-or-later
# The frictional model (assemble --model frictional; docs/MODEL-frictional.md
# "The frictional model"): the default stream is unchanged by --model
# paper; the model's header keys; bad values of every new option exit 2
# with a message and empty stdout, bad header keys exit 1; 300 events with
# --check (equilibrium, residual, sides) and update / downdate against
# --exact (load factors to 1e-8); the slip stats and max_overlap_ratio;
# a frictional run is deterministic.
. "$TESTS/lib.sh"
events() { awk '/^section /{f=($2=="events"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f' "$1"; }
nohist() { grep -v '^history ' "$1"; }

"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" >sp.dem
"$BIN/assemble" sp.dem >paper.dem
"$BIN/assemble" --model paper sp.dem >paper2.dem
"$BIN/assemble" --model frictional sp.dem >fr.dem

# 1. the default is the paper's model, byte for byte; the model's keys
nohist paper.dem >paper.nh; nohist paper2.dem >paper2.nh; nohist fr.dem >fr.nh
check "--model paper is the default stream (history line aside)" cmp -s paper.nh paper2.nh
check "... and --model frictional is not (the comparison can fail)" sh -c '! cmp -s paper.nh fr.nh'
check "default: no material_model / material_friction / material_shear_teeth keys" \
    sh -c '! grep -q "^material_model\|^material_friction \|^material_shear_teeth" paper.dem'
check "frictional: keys material_model frictional, friction 0.5, 3 teeth, contact stiffness 1" \
    sh -c 'grep -q "^material_model frictional$" fr.dem && grep -q "^material_friction 0.5$" fr.dem &&
           grep -q "^material_shear_teeth 3$" fr.dem && grep -q "^material_contact_stiffness 1$" fr.dem'
check "frictional: the intact bonds' friction slope mu_b defaults to 0.5" \
    grep -q '^material_friction_slope 0.5$' fr.dem
"$BIN/assemble" --model frictional --friction-slope 0 --friction 0.3 --shear-teeth 5 \
    --contact-stiffness 2 sp.dem >fr2.dem
check "frictional: given values are written (slope 0, friction 0.3, 5 teeth, stiffness 2)" \
    sh -c 'grep -q "^material_friction_slope 0$" fr2.dem && grep -q "^material_friction 0.3$" fr2.dem &&
           grep -q "^material_shear_teeth 5$" fr2.dem && grep -q "^material_contact_stiffness 2$" fr2.dem'
"$BIN/load-step" --events 20 --frames-every 0 paper.dem >p1.run
"$BIN/load-step" --events 20 --frames-every 0 paper2.dem >p2.run
check "--model paper runs the paper's events" test "$(events p1.run | md5sum)" = "$(events p2.run | md5sum)"

# 2. usage errors (exit 2, message, empty stdout) and bad header keys (exit 1)
# the model settles its slip statuses for u = lambda u1 only: non-proportional loading is refused
"$BIN/assemble" --model frictional --loading confined --confinement 2 sp.dem >frc.dem
expect_fail 2 "runs under proportional loading only" "$BIN/load-step" frc.dem
printf 'kind\tuntil\ttarget\naxial\tnone\t-\n' >ax.tsv
expect_fail 2 "runs under proportional loading only" "$BIN/load-step" --path ax.tsv fr.dem
expect_fail 2 "model" "$BIN/assemble" --model granular sp.dem
expect_fail 2 "friction" "$BIN/assemble" --model frictional --friction -0.1 sp.dem
expect_fail 2 "friction" "$BIN/assemble" --model frictional --friction 11 sp.dem
expect_fail 2 "friction" "$BIN/assemble" --model frictional --friction abc sp.dem
expect_fail 2 "shear-teeth" "$BIN/assemble" --model frictional --shear-teeth 0 sp.dem
expect_fail 2 "shear-teeth" "$BIN/assemble" --model frictional --shear-teeth 1001 sp.dem
expect_fail 2 "shear-teeth" "$BIN/assemble" --model frictional --shear-teeth 2.5 sp.dem
expect_fail 2 "contact-stiffness" "$BIN/assemble" --model frictional --contact-stiffness 0 sp.dem
expect_fail 2 "--friction needs --model frictional" "$BIN/assemble" --friction 0.3 sp.dem
expect_fail 2 "--shear-teeth needs --model frictional" "$BIN/assemble" --shear-teeth 2 sp.dem
expect_fail 2 "--contact is the paper model's option" "$BIN/assemble" --model frictional --contact sp.dem
expect_fail 2 "--shear-softening is the paper model's option" \
    "$BIN/assemble" --model frictional --shear-softening 2 sp.dem
sed 's/^material_model frictional$/material_model granular/' fr.dem >bad1.dem
expect_fail 1 "material_model is 'granular'" "$BIN/load-step" bad1.dem
sed 's/^material_shear_teeth 3$/material_shear_teeth 0/' fr.dem >bad2.dem
expect_fail 1 "bad material header: the shear teeth must be in [1, 1000]" "$BIN/load-step" bad2.dem
sed 's/^material_friction 0.5$/material_friction -1/' fr.dem >bad3.dem
expect_fail 1 "friction must be in [0, 10]" "$BIN/load-step" bad3.dem

# 3. 300 events with --check; update / downdate = --exact
"$BIN/load-step" --check --events 300 --frames-every 0 --stats fr.dem >fr.run 2>fr.st
rc=$?
check "frictional: 300 events with --check, exit 0 ($rc)" test $rc -eq 0 -a "$(stat_of events fr.st)" -eq 300
imb=$(stat_of max_imbalance fr.st); res=$(stat_of max_residual fr.st)
check "frictional: equilibrium at every event ($imb <= 1e-9)" awk -v v="$imb" 'BEGIN{exit !(v <= 1e-9)}'
check "frictional: residual at every event ($res <= 1e-10)" awk -v v="$res" 'BEGIN{exit !(v <= 1e-10)}'
check "frictional: contacts slid (slip changes $(stat_of slip_changes fr.st) > 0)" \
    test "$(stat_of slip_changes fr.st)" -gt 0
check "frictional: contacts at the end ($(stat_of contacts fr.st) > 0)" test "$(stat_of contacts fr.st)" -gt 0
n5=$(events fr.run | awk -F'\t' '$9==2' | wc -l)
check "frictional: shear teeth fail ($n5 shear events)" test "$n5" -gt 0
for k in slip_iterations slip_changes slip_refactorizations slip_extrapolations slip_capped \
         slip_unsettled max_slip_violation contacts max_overlap_ratio; do
    check "stat $k present" test -n "$(stat_of $k fr.st)"
done
"$BIN/load-step" --check --events 300 --frames-every 0 --exact fr.dem >frx.run
check "frictional: update/downdate = --exact (same elements and modes)" \
    test "$(events fr.run | cut -f1,8,9 | md5sum)" = "$(events frx.run | cut -f1,8,9 | md5sum)"
worst=$(paste <(events fr.run) <(events frx.run) | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "frictional: update vs exact load factors ($worst <= 1e-8)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'

# 3b. the slip loops (load-step --slip-loop; docs/MODEL-frictional.md, "The slip loop"):
# combined (the default) runs the reference loop's passes with one factor update per pass,
# so its events are the reference's (3.5e-11 measured); secant takes another path to the
# same tolerance and must still agree with --exact
"$BIN/load-step" --check --events 300 --frames-every 0 --slip-loop reference fr.dem >frr.run
check "frictional: --slip-loop combined (default) = reference (same elements and modes)" \
    test "$(events fr.run | cut -f1,8,9 | md5sum)" = "$(events frr.run | cut -f1,8,9 | md5sum)"
worst=$(paste <(events fr.run) <(events frr.run) | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "frictional: combined vs reference load factors ($worst <= 1e-9)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-9)}'
check "frictional: combined: no secant steps" test "$(stat_of slip_extrapolations fr.st)" -eq 0
"$BIN/load-step" --check --events 300 --frames-every 0 --stats --slip-loop secant fr.dem >frs.run 2>frs.st
"$BIN/load-step" --check --events 300 --frames-every 0 --exact --slip-loop secant fr.dem >frsx.run
check "frictional: secant: $(stat_of slip_extrapolations frs.st) secant steps > 0" \
    test "$(stat_of slip_extrapolations frs.st)" -gt 0
check "frictional: secant: update/downdate = --exact (same elements and modes)" \
    test "$(events frs.run | cut -f1,8,9 | md5sum)" = "$(events frsx.run | cut -f1,8,9 | md5sum)"
worst=$(paste <(events frs.run) <(events frsx.run) | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "frictional: secant: update vs exact load factors ($worst <= 1e-8)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'
expect_fail 2 "slip-loop" "$BIN/load-step" --slip-loop plain fr.dem
expect_fail 2 "slip-loop" "$BIN/load-step" --slip-loop fr.dem

# 4. deterministic; the overlap stat under the paper's rules too
"$BIN/load-step" --events 100 --frames-every 10 fr.dem >d1.run
"$BIN/load-step" --events 100 --frames-every 10 fr.dem >d2.run
check "frictional: the same bytes twice (history aside)" \
    test "$(nohist d1.run | md5sum)" = "$(nohist d2.run | md5sum)"
"$BIN/load-step" --events 250 --frames-every 0 --stats paper.dem >pp.run 2>pp.st
ov=$(stat_of max_overlap_ratio pp.st)
check "paper: max_overlap_ratio is reported and positive ($ov)" awk -v v="$ov" 'BEGIN{exit !(v > 0)}'
check "paper: no slip stats" test -z "$(stat_of slip_iterations pp.st)$(stat_of contacts pp.st)"

# 5. the frictional model runs with the stability check unless --stability-every is given
"$BIN/load-step" --events 30 --frames-every 0 --stats fr.dem >s1.run 2>s1.st
"$BIN/load-step" --events 30 --frames-every 0 --stability-every 0 --stats fr.dem >s0.run 2>s0.st
check "frictional: stability checked by default ($(stat_of stability_checks s1.st) checks)" \
    test "$(stat_of stability_checks s1.st)" -gt 0
check "frictional: --stability-every 0 turns it off" test -z "$(stat_of stability_checks s0.st)"
check "paper: no stability check by default" test -z "$(stat_of stability_checks pp.st)"
