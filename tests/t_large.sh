# SPDX-License-Identifier: GPL-2.0-or-later
# Large displacements (load-step --geometry updated; docs/MODEL-mechanics.md
# "Large displacements", lib/engine/updated.c): bad values of every new option exit 2
# with a message and empty stdout; the frozen default is unchanged by the
# new options' defaults; in the small-strain limit the updated loop gives
# the frozen load factors (first event to 1e-12, every event that raises
# the running peak within 20 x the peak strain, the difference first order
# in the strain); under displacement control the axial strain never steps
# back, the axial stress is the reaction over W, equilibrium holds to the
# tolerance at every event, frames hold the total displacement; the run is
# deterministic; instability events (mode 6) are read by crack-stats.
. "$TESTS/lib.sh"
col() { section_rows events "$1" | awk -v c="$2" '{print $c}'; }

"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" >sp.dem
"$BIN/assemble" sp.dem >a.dem
"$BIN/assemble" --loading uniaxial-lateral sp.dem >ul.dem

# 1. usage errors: exit 2, a message, empty stdout
expect_fail 2 "geometry" "$BIN/load-step" --geometry bent a.dem
expect_fail 2 "control" "$BIN/load-step" --geometry updated --control stress a.dem
expect_fail 2 "geometry-tol" "$BIN/load-step" --geometry updated --geometry-tol -1 a.dem
expect_fail 2 "geometry-tol" "$BIN/load-step" --geometry updated --geometry-tol 2 a.dem
expect_fail 2 "max-increment" "$BIN/load-step" --geometry updated --max-increment -0.1 a.dem
expect_fail 2 "max-increment" "$BIN/load-step" --geometry updated --max-increment 1.5 a.dem
expect_fail 2 "need --geometry updated" "$BIN/load-step" --control displacement a.dem
expect_fail 2 "need --geometry updated" "$BIN/load-step" --geometry-tol 0.1 a.dem
expect_fail 2 "need --geometry updated" "$BIN/load-step" --max-increment 0.01 a.dem
# issue 35 item 10: each refusal names the option that was given, and only it
expect_fail 2 "--stability-every runs on --geometry frozen only" "$BIN/load-step" --geometry updated --stability-every 1 a.dem
printf 'kind\tuntil\ttarget\naxial\tnone\t-\n' >p.path
expect_fail 2 "--geometry updated does not run --path" "$BIN/load-step" --geometry updated --path p.path a.dem
"$BIN/assemble" --bending 0.1 sp.dem >bend.dem
expect_fail 2 "a stream assembled with --bending runs on --geometry frozen only" "$BIN/load-step" --geometry updated bend.dem
"$BIN/load-step" --geometry updated --stability-every 1 a.dem 2>r1.err >/dev/null
"$BIN/load-step" --geometry updated --path p.path a.dem 2>r2.err >/dev/null
"$BIN/load-step" --geometry updated bend.dem 2>r3.err >/dev/null
check "the three refusals name one option each (not --path/--bending, not --stability-every/--bending, not --stability-every/--path)" \
    sh -c '! grep -qE -- "--path|--bending" r1.err && ! grep -qE -- "--stability-every|--bending" r2.err && ! grep -qE -- "--stability-every|--path" r3.err'
"$BIN/load-step" --help >help.txt
check "--residual-tol's help gives both roles: the frozen loop's refactor trigger, the updated loop's equilibrium tolerance" \
    sh -c 'grep -- "--residual-tol" help.txt | grep -q -- "--geometry frozen: refactor when a solve.s |K u - F| / |F| exceeds this; --geometry updated: the equilibrium tolerance of each restoration, |R| / |F_ext| <= this"'
expect_fail 2 "held under" "$BIN/load-step" --geometry updated --control displacement ul.dem

# 2. the frozen default: --geometry frozen is the default, byte for byte
"$BIN/load-step" --events 30 a.dem >f1.dem
"$BIN/load-step" --events 30 --geometry frozen a.dem >f2.dem
nohist() { grep -v '^history ' "$1"; }
check "--geometry frozen is the default (same bytes, history line aside)" \
    sh -c "grep -v '^history ' f1.dem >f1.nh; grep -v '^history ' f2.dem >f2.nh; cmp -s f1.nh f2.nh"

# 3. the small-strain limit: K x 1e3 and x 1e6 (strength kept), 40 events
for sc in 1e3 1e6; do
    "$BIN/assemble" --stiffness-scale $sc sp.dem >s$sc.dem
    "$BIN/load-step" --events 40 s$sc.dem >fz$sc.dem
    "$BIN/load-step" --events 40 --geometry updated --stats=u$sc.stats s$sc.dem >up$sc.dem
done
paste <(col fz1e6.dem 2) <(col up1e6.dem 2) | head -1 >first.txt
check "small strain: the first event's load factor is the frozen one to 1e-12" \
    close_rel "$(cut -f2 first.txt)" "$(cut -f1 first.txt)" 1e-12
for sc in 1e3 1e6; do
    paste <(col fz$sc.dem 2) <(col fz$sc.dem 8) <(col up$sc.dem 2) <(col up$sc.dem 8) |
        awk '{ if ($1 >= run) { d = ($1 - $3) / $1; if (d < 0) d = -d; if (d > m) m = d }
               if ($1 > run) run = $1; if ($2 != $4) bad++ }
             END { printf "%.17g %d\n", m, bad + 0 }' >diff$sc.txt
done
eps6=$(stat_of axial_strain_at_peak u1e6.stats)
d3=$(cut -d' ' -f1 diff1e3.txt); d6=$(cut -d' ' -f1 diff1e6.txt)
check "small strain (K x 1e6, peak strain $eps6): the same 40 elements in the same order" \
    test "$(cut -d' ' -f2 diff1e6.txt)" = 0
check "small strain: running-peak load factors within 20 x the peak strain ($d6)" \
    awk -v d="$d6" -v e="$eps6" 'BEGIN{exit !(d <= 20 * e && d < 1e-7)}'
check "small strain: the difference is first order in the strain (x 1e-3 from K x 1e3 to 1e6: $d3 -> $d6)" \
    awk -v a="$d3" -v b="$d6" 'BEGIN{r = b / a; exit !(r > 5e-4 && r < 2e-3)}'

# 4. displacement control on the deformed geometry, biaxial 4:1, to 1 % strain
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.01 \
    --frames-every 5 --stats=d.stats a.dem >d.dem
rc=$?
check "displacement control: exit 0, stopped at the strain" \
    test "$rc" = 0 -a "$(stat_of stop d.stats)" = strain
monotone() { col d.dem 5 | awk '{ if ($1 < last) bad++; last = $1 } END { exit !(NR > 10 && bad == 0) }'; }
check "displacement control: the axial strain never steps back" monotone
check "displacement control: the last event is at >= 1 % strain" \
    awk -v e="$(col d.dem 5 | tail -1)" 'BEGIN{exit !(e >= 0.01)}'
reaction() {
    section_rows events d.dem | awk -v W="$(header_value box_width a.dem)" '
        { d1 = $3 - $2 / W; d2 = $4 - $3 / 4; s = $3 < 0 ? -$3 : $3
          if (d1 * d1 > (1e-12 * s) ^ 2 || d2 * d2 > (1e-12 * s) ^ 2) bad++ }
        END { exit !(NR > 0 && bad == 0) }'
}
check "displacement control: axial stress = load factor (the reaction) / W, lateral = axial / 4" reaction
check "equilibrium at every event: max |R| / |F| <= --residual-tol 1e-10, none unsettled" \
    awk -v r="$(stat_of max_equilibrium_residual d.stats)" -v u="$(stat_of unsettled d.stats)" \
        'BEGIN{exit !(r <= 1e-10 && u == 0)}'
# frames: the total displacement; the top platen's u_top = -strain H
section_rows frames d.dem | tail -1 >lastframe.txt
check "frames: the last frame's u_top is -axial strain x H (the total displacement)" \
    awk -v H="$(header_value box_height a.dem)" '{ d = $6 + $4 * H; if (d < 0) d = -d; exit !(NF >= 8 && d <= 1e-12 * H) }' lastframe.txt
check "stats: the updated loop's keys" sh -c 'for k in geometry_updates geometry_refactors equilibrium_iterations max_equilibrium_residual contacts_formed instability_events instability_max_grain_share energy_released; do grep -q "^$k	" d.stats || exit 1; done'
"$BIN/load-step" --events 30 --stats=f.stats a.dem >/dev/null
check "... a frozen run's stats have no geometry_updates" sh -c '! grep -q "^geometry_updates" f.stats'
check "instabilities section: event grain energy force_drop grains_moved" \
    sh -c "grep -A1 '^section instabilities ' d.dem | tail -1 | grep -q '^event	grain	energy	force_drop	grains_moved$'"

# 5. deterministic
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.01 \
    --frames-every 5 --stats=d.stats a.dem >d2.dem
check "the same command gives the same bytes" cmp -s d.dem d2.dem

# 6. downstream: crack-stats reads a run with instability events (mode 6)
"$BIN/assemble" --model frictional --loading confined --confinement 3 sp.dem >fc.dem
"$BIN/load-step" --geometry updated --control displacement --events 120 --frames-every 0 \
    --stats=fc.stats fc.dem >fc.run
check "frictional, confined S = 3: runs on the updated loop (refused on the frozen one)" \
    test "$(stat_of events fc.stats)" -gt 0
mkdir -p cs
"$BIN/crack-stats" --out cs fc.run >/dev/null 2>cs.err
check "crack-stats reads an updated run (instability events are not cracks)" test $? = 0
nin=$(stat_of instability_events fc.stats)
check "instability events: as many rows in the instabilities section as the stat ($nin)" \
    test "$(section_count fc.run instabilities)" = "$nin"

# 7. sliding contacts (the frictional run of 6 to 1.5 % strain): Newton on the
# consistent tangent (UMFPACK LU, the mu kn coupling of sliding contacts)
# brings every restoration to --residual-tol, with no sticking tangents, no
# dynamic relaxation and none unsettled; the symmetric tangent alone needed 8
# sticking restorations, 7 relaxations and 24 951 iterations here (939 now)
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.015 --frames-every 0 \
    --stats=sl.stats fc.dem >sl.run
rc=$?
check "sliding contacts: exit 0, stopped at the strain" \
    test "$rc" = 0 -a "$(stat_of stop sl.stats)" = strain
check "sliding contacts: every restoration to 1e-10 (max $(stat_of max_equilibrium_residual sl.stats)), none unsettled" \
    awk -v r="$(stat_of max_equilibrium_residual sl.stats)" -v u="$(stat_of unsettled sl.stats)" \
        'BEGIN{exit !(r <= 1e-10 && u == 0)}'
check "sliding contacts: no sticking tangents, no dynamic relaxation" \
    test "$(stat_of stick_restores sl.stats)" = 0 -a "$(stat_of relaxations sl.stats)" = 0
check "sliding contacts: fewer than 2000 Newton iterations ($(stat_of equilibrium_iterations sl.stats))" \
    test "$(stat_of equilibrium_iterations sl.stats)" -lt 2000
