# SPDX-License-Identifier: GPL-2.0-or-later
# Laboratory boundaries (assemble --sides, --platen-friction;
# docs/MODEL-boundaries.md, lib/boundary.c): bad values exit 2 with a
# message and empty stdout, bad header values exit 1; the defaults write
# no new key (the same bytes as before); a membrane under uniaxial-axial
# loading (no pressure) gives the platen case's load factors exactly; under
# biaxial loading its pressure is a quarter of the axial stress and its
# resultant length the specimen's height; confined on the updated loop the
# lateral stress is the held confinement at every event; platen contacts
# slide at exactly mu, never above it; the frozen loop refuses platen
# friction (exit 2).
. "$TESTS/lib.sh"
col() { section_rows events "$1" | awk -v c="$2" '{print $c}'; }

"$BIN/pack" --width 5 --height 10 --seed 3 | "$BIN/cement" >sp.dem
H=$(header_value box_height sp.dem)

# 1. usage errors: exit 2, a message, empty stdout
expect_fail 2 "sides" "$BIN/assemble" --sides rubber sp.dem
expect_fail 2 "platen-friction" "$BIN/assemble" --platen-friction -0.1 sp.dem
expect_fail 2 "platen-friction" "$BIN/assemble" --platen-friction 11 sp.dem
expect_fail 2 "platen-friction" "$BIN/assemble" --platen-friction abc sp.dem
"$BIN/assemble" --platen-friction 0.3 sp.dem >pf.dem
expect_fail 2 "runs on --geometry updated only" "$BIN/load-step" pf.dem

# 2. the defaults: no new header key, the same bytes as without the options
"$BIN/assemble" sp.dem >a.dem
"$BIN/assemble" --sides platen --platen-friction 0 sp.dem >a0.dem
check "defaults: --sides platen --platen-friction 0 is the default stream, byte for byte (history aside)" \
    sh -c "grep -v '^history ' a.dem >a.nh; grep -v '^history ' a0.dem >a0.nh; cmp -s a.nh a0.nh"
check "defaults: no loading_sides or loading_platen_friction key" \
    sh -c "! grep -q '^loading_sides\|^loading_platen_friction' a.dem"
check "platen friction: the header key" test "$(header_value loading_platen_friction pf.dem)" = 0.3

# 3. bad header values: exit 1 with the key named
"$BIN/assemble" --sides membrane sp.dem >m.dem
sed 's/^loading_sides membrane/loading_sides rubber/' m.dem >bad1.dem
expect_fail 1 "loading_sides" "$BIN/load-step" bad1.dem
sed 's/^loading_platen_friction .*/loading_platen_friction 20/' pf.dem >bad2.dem
expect_fail 1 "bad loading header: the platen friction must be in [0, 10]" "$BIN/load-step" --geometry updated bad2.dem
sed 's/^loading_platen_friction .*/loading_platen_friction x/' pf.dem >bad3.dem
expect_fail 1 "loading_platen_friction" "$BIN/load-step" --geometry updated bad3.dem

# 4. uniaxial-axial: a membrane at no pressure is the free sides' case (the
#    same K and load: the same load factors), only the gauge grains differ
"$BIN/assemble" --loading uniaxial-axial sp.dem >ua.dem
"$BIN/assemble" --loading uniaxial-axial --sides membrane sp.dem >uam.dem
"$BIN/load-step" --events 60 ua.dem >ua.out 2>/dev/null
"$BIN/load-step" --events 60 uam.dem >uam.out 2>/dev/null
paste <(col ua.out 2) <(col uam.out 2) <(col ua.out 8) <(col uam.out 8) |
    awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > 1e-12 * $1 || $3 != $4) bad++; n++ }
         END { exit !(n == 60 && bad == 0) }'
check "uniaxial-axial: membrane and free sides, 60 events: load factors to 1e-12, same elements" test $? -eq 0

# 5. biaxial, frozen: the membrane's pressure and length, equilibrium checked
"$BIN/load-step" --events 80 --check --stats=m.stats m.dem >m.out 2>m.err
rc=$?
check "membrane biaxial: 80 events or a collapse, --check passed (exit $rc)" \
    sh -c "[ $rc -eq 0 -o $rc -eq 3 ] && ! grep -q 'check failed' m.err"
check "membrane biaxial: lateral stress = axial / 4 at every event" \
    sh -c "$(declare -f section_rows); section_rows events m.out | awk '{ d = \$3 / 4 - \$4; if (d < 0) d = -d; if (d > 1e-12 * \$3) bad++ } END { exit bad > 0 }'"
check "membrane biaxial: the resultant's length is the height ($H) to 1e-12" \
    close_rel "$(stat_of membrane_resultant_length m.stats)" "$H" 1e-12
check "membrane biaxial: membrane grains on both sides" \
    test "$(stat_of membrane_grains m.stats)" -ge 4
lat=$(col m.out 6 | tail -1)
check "membrane biaxial: the lateral strain is measured ($lat)" awk -v v="$lat" 'BEGIN { exit !(v != 0) }'

# 6. confined on the updated loop, frictional, with a membrane: the lateral
#    stress is the held confinement at every event
"$BIN/assemble" --model frictional --loading confined --confinement 3 --sides membrane sp.dem >cm.dem
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.004 --check \
    --stats=cm.stats cm.dem >cm.out
check "membrane confined, updated: exit 0 with --check" test $? -eq 0
check "membrane confined, updated: lateral stress 3 at every event" \
    sh -c "$(declare -f section_rows); section_rows events cm.out | awk '{ if (\$4 != 3) bad++; n++ } END { exit !(n > 0 && bad == 0) }'"
acc=$("$BIN/load-step" --help | sed -n 's/.*--solver-accept X.*\[default \([^]]*\)\].*/\1/p')
check "membrane confined, updated: accepted residuals at most --solver-accept's default ($acc)" \
    awk -v r="$(stat_of max_equilibrium_residual cm.stats)" -v a="$acc" 'BEGIN { exit !(a > 0 && r <= a) }'

# 7. platen friction on the updated loop: contacts slide at exactly mu,
#    none above it (mu 0.05: a lubricated platen; to 0.2 % strain, 8 events,
#    where 6 of the 7 closed contacts slide: to 0.4 % took 4x the CPU for 5)
"$BIN/assemble" --model frictional --loading confined --confinement 3 --sides membrane \
    --platen-friction 0.05 sp.dem >pl.dem
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.002 --check \
    --stats=pl.stats pl.dem >pl.out
check "platen friction 0.05: exit 0 with --check" test $? -eq 0
check "platen friction 0.05: some closed platen contacts slide ($(stat_of platen_sliding pl.stats) of $(stat_of platen_contacts pl.stats))" \
    test "$(stat_of platen_sliding pl.stats)" -ge 1
check "platen friction 0.05: no contact above mu |fn| (largest ratio $(stat_of max_platen_friction_ratio pl.stats))" \
    awk -v r="$(stat_of max_platen_friction_ratio pl.stats)" 'BEGIN { exit !(r <= 1 + 1e-12 && r >= 1 - 1e-12) }'
check "platen friction: stats only when on" sh -c "! grep -q '^platen_' cm.stats"

# 8. a confined run's events may carry a negative load factor (the axial
#    stress below the confinement past a peak under displacement control):
#    read by flow and crack-stats; a proportional run's are refused (t_crack_stats)
awk '$1=="section"{on=($2=="events"); skip=2; print; next}
     on && skip>0 {skip--; print; next}
     on && !done {$2 = -0.25; done=1; OFS="\t"; $1=$1; print; next} {print}' cm.out >neg.dem
check "confined: the edited stream has a negative load factor" \
    sh -c "$(declare -f section_rows); section_rows events neg.dem | head -1 | awk '{ exit !(\$2 < 0) }'"
"$BIN/crack-stats" --stats neg.dem >/dev/null 2>neg.err
check "confined: crack-stats reads a negative load factor (exit 0)" test $? -eq 0
"$BIN/flow" neg.dem >/dev/null 2>negf.err
check "confined: flow reads a negative load factor (exit 0)" test $? -eq 0

# 9. every loading, both models, with a membrane: the frozen loop's events
#    pass --check (exit 0, or 3 for a collapse, which is a result); the
#    paper's rules on the updated loop with platen friction too
bad=""
for L in biaxial uniaxial-axial uniaxial-lateral hydrostatic; do
    for model in paper frictional; do
        "$BIN/assemble" --model $model --loading $L --sides membrane sp.dem >lm.dem &&
            "$BIN/load-step" --events 20 --check lm.dem >/dev/null 2>lm.err
        rc=$?
        { [ $rc -eq 0 ] || [ $rc -eq 3 ]; } && ! grep -q "check failed" lm.err || bad="$bad $L/$model:$rc"
    done
done
check "membrane: every loading under both models, 20 events with --check (bad:${bad:- none})" test -z "$bad"
"$BIN/assemble" --loading biaxial --sides membrane --platen-friction 0.3 sp.dem >lp.dem
"$BIN/load-step" --geometry updated --events 20 --check --stats=lp.stats lp.dem >/dev/null 2>lp.err
check "paper's rules, membrane and platen friction, updated loop: 20 events with --check" test $? -eq 0
