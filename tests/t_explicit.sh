# SPDX-License-Identifier: GPL-2.0-or-later
# The explicit mode (load-step --solver explicit, lib/engine/explicit.c;
# docs/MODEL-large.md, "The explicit mode"): bad values of every new option
# exit 2 with a message and empty stdout; the combinations its declarations
# refuse exit 2; --solver event is the default, byte for byte; against the
# event-driven loop on the same (updated) geometry, the first failure is the
# same element at the stress the rate predicts, and its error falls as the
# rate falls; the stream is the updated loop's (events at the failures,
# frames of the total displacement, the strain never stepping back);
# reruns are byte-identical.
. "$TESTS/lib.sh"
col() { section_rows events "$1" | awk -v c="$2" '{print $c}'; }

"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" >sp.dem
"$BIN/assemble" sp.dem >a.dem
X="--geometry updated --control displacement --solver explicit"

# 1. bad values of the new options: exit 2, a message, empty stdout
expect_fail 2 "solver" "$BIN/load-step" --geometry updated --solver implicit a.dem
expect_fail 2 "solver" "$BIN/load-step" --geometry updated --solver "" a.dem
for v in 0 -1e-6 0.5 abc nan inf; do
    expect_fail 2 "explicit-rate" "$BIN/load-step" $X --until-strain 0.01 --explicit-rate "$v" a.dem
done
for v in -0.1 1 abc nan; do
    expect_fail 2 "explicit-damping" "$BIN/load-step" $X --until-strain 0.01 --explicit-damping "$v" a.dem
done
for v in -1e-5 2 abc nan; do
    expect_fail 2 "explicit-settle" "$BIN/load-step" $X --until-strain 0.01 --explicit-settle "$v" a.dem
done

# 2. the combinations the explicit strategy does not run (its declarations
# and the rules of event_options.c)
expect_fail 2 "--explicit-rate, --explicit-damping and --explicit-settle need --solver explicit" \
    "$BIN/load-step" --geometry updated --control displacement --explicit-rate 1e-6 a.dem
expect_fail 2 "--explicit-rate, --explicit-damping and --explicit-settle need --solver explicit" \
    "$BIN/load-step" --explicit-damping 0.5 a.dem
expect_fail 2 "--explicit-rate, --explicit-damping and --explicit-settle need --solver explicit" \
    "$BIN/load-step" --geometry updated --explicit-settle 1e-4 a.dem
expect_fail 2 "--solver explicit needs --geometry updated" \
    "$BIN/load-step" --solver explicit --until-strain 0.01 a.dem
expect_fail 2 "--solver explicit does not run the proportional loading" \
    "$BIN/load-step" --geometry updated --solver explicit --until-strain 0.01 a.dem
expect_fail 2 "--solver explicit needs --until-strain" "$BIN/load-step" $X a.dem
expect_fail 2 "--geometry-tol and --max-increment steer the event-driven loop" \
    "$BIN/load-step" $X --until-strain 0.01 --max-increment 1e-4 a.dem
expect_fail 2 "--geometry-tol and --max-increment steer the event-driven loop" \
    "$BIN/load-step" $X --until-strain 0.01 --geometry-tol 0.1 a.dem
expect_fail 2 "--solver explicit does not run --stability-every" \
    "$BIN/load-step" $X --until-strain 0.01 --stability-every 1 a.dem
"$BIN/assemble" --bending 0.1 sp.dem >bend.dem
expect_fail 2 "--solver explicit does not run a stream assembled with --bending" \
    "$BIN/load-step" $X --until-strain 0.01 bend.dem
printf 'kind\tuntil\ttarget\naxial\tnone\t-\n' >p.path
expect_fail 2 "--solver explicit does not run --path" \
    "$BIN/load-step" $X --until-strain 0.01 --path p.path a.dem
"$BIN/assemble" --loading uniaxial-lateral sp.dem >ul.dem
expect_fail 2 "held under" "$BIN/load-step" $X --until-strain 0.01 ul.dem

# 3. --solver event is the default: the same bytes (history line aside)
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.004 a.dem >e1.dem
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.004 --solver event \
    a.dem >e2.dem
check "--solver event is the default (same bytes, history line aside)" \
    sh -c "grep -v '^history ' e1.dem >e1.nh; grep -v '^history ' e2.dem >e2.nh; cmp -s e1.nh e2.nh"

# 4. the first failure against the event-driven loop on the same geometry.
# The reference: the updated loop at --max-increment 1e-5 (its rates'
# linear prediction over an increment misplaces the failure by ~1e-3 of
# the load at the default 1e-3; at 1e-5 the first failure's stress moves by
# 2.5e-4 from 1e-4 and converges linearly: docs/studies/2026-12-25-explicit.md).
# The prediction: the specimen's interior lags the platen by about the time a
# wave takes across its height, n_h = H / (2 mean radius) steps at the ~1
# grain per step of density-scaled masses, so the first failure's stress is
# off by at most rate x n_h / (its strain), and the error falls with the rate.
"$BIN/load-step" --geometry updated --control displacement --max-increment 1e-5 --events 1 \
    --frames-every 0 a.dem >ref.dem
H=$(header_value box_height a.dem)
rmean=$(section_rows grains a.dem | awk '{s += $4; n++} END {printf "%.17g", s / n}')
sref=$(col ref.dem 3) eref=$(col ref.dem 5) elref=$(col ref.dem 8)
for r in 1e-6 1e-7; do
    "$BIN/load-step" $X --explicit-rate $r --until-strain 0.03 --events 1 --frames-every 0 \
        --stats=x$r.stats a.dem >x$r.dem
    s=$(col x$r.dem 3) el=$(col x$r.dem 8)
    err=$(awk -v a="$s" -v b="$sref" 'BEGIN{d = (a - b) / b; printf "%.6g", d < 0 ? -d : d}')
    bound=$(awk -v r=$r -v H="$H" -v rm="$rmean" -v e="$eref" 'BEGIN{printf "%.6g", r * H / (2 * rm) / e}')
    echo "$err" >err$r.txt
    check "rate $r: the first failure is the event-driven loop's element ($el, $elref)" \
        test "$el" = "$elref"
    check "rate $r: its stress within the rate's prediction (error $err <= rate n_h / strain = $bound)" \
        awk -v a="$err" -v b="$bound" 'BEGIN{exit !(a <= b)}'
done
check "the first failure converges as the rate falls: error at 1e-7 ($(cat err1e-7.txt)) <= 1/5 of 1e-6's ($(cat err1e-6.txt))" \
    awk -v a="$(cat err1e-7.txt)" -v b="$(cat err1e-6.txt)" 'BEGIN{exit !(a <= b / 5)}'
# ... and the failures after it, settled (--explicit-settle 1e-4: after each
# failure the platen holds until |R| / |F_ext| <= 1e-4, the event-driven
# loop's rule): the reference's first 12 failures, element and mode, each
# stress within the rate's prediction at 1e-7, the worst error falling from
# 1e-6 to 1e-7
"$BIN/load-step" --geometry updated --control displacement --max-increment 1e-5 --events 12 \
    --frames-every 0 a.dem >ref12.dem
for r in 1e-6 1e-7; do
    "$BIN/load-step" $X --explicit-rate $r --explicit-settle 1e-4 --until-strain 0.03 --events 12 \
        --frames-every 0 --stats=s$r.stats a.dem >s$r.dem
    paste <(section_rows events ref12.dem) <(section_rows events s$r.dem) |
        awk -v r=$r -v H="$H" -v rm="$rmean" '
            { e = ($15 - $3) / $3; e = e < 0 ? -e : e; b = r * H / (2 * rm) / $5
              if (e > w) w = e; if (e > b) out++; if ($8 != $20 || $9 != $21) other++ }
            END { printf "%d %d %d %.6g\n", NR, other + 0, out + 0, w }' >seq$r.txt
done
read -r n6 o6 b6 w6 <seq1e-6.txt
read -r n7 o7 b7 w7 <seq1e-7.txt
# (with every grain a body on the updated geometry, one of the twelve
# differs at 1e-6, none at 1e-7: the differences fall with the rate)
check "settled, 1e-7: the reference's 12 failures, element and mode ($n7 events; $o7 other)" \
    test "$n6" = 12 -a "$n7" = 12 -a "$o7" = 0
check "settled: no more other failures at 1e-7 than at 1e-6 ($o7, $o6)" test "$o7" -le "$o6"
check "settled, 1e-7: every failure's stress within rate n_h / its strain ($b7 beyond; worst $w7)" \
    test "$b7" = 0
check "settled: the worst error falls with the rate ($w6 at 1e-6, $w7 at 1e-7: at least 5 x)" \
    awk -v a="$w7" -v b="$w6" 'BEGIN{exit !(a <= b / 5)}'
check "settled: steps at the held platen counted ($(stat_of explicit_settle_steps s1e-7.stats))" \
    test "$(stat_of explicit_settle_steps s1e-7.stats)" -gt 0
check "no linear solve for the steps: no equilibrium iterations, the explicit stats" \
    sh -c '! grep -q "^equilibrium_iterations" x1e-7.stats && grep -q "^explicit_steps	" x1e-7.stats'

# 5. the stream: the updated loop's sections, events at the failures only,
# the strain never stepping back, frames of the total displacement, a stop
# at the platen's travel; readable downstream
"$BIN/load-step" $X --explicit-rate 1e-5 --until-strain 0.008 --frames-every 5 --stats=d.stats \
    a.dem >d.dem
rc=$?
check "explicit: exit 0, stopped at --until-strain" test "$rc" = 0 -a "$(stat_of stop d.stats)" = strain
check "explicit: the steps are the platen's travel over the rate ($(stat_of explicit_steps d.stats) ~ 800)" \
    awk -v n="$(stat_of explicit_steps d.stats)" 'BEGIN{exit !(n >= 799 && n <= 801)}'
check "explicit: events at failures only (modes 1-3), at least 10" \
    sh -c "col() { awk '\$1==\"section\"{on=(\$2==\"events\"); skip=2; next} \$1==\"end_stream\"{on=0} on && skip>0 {skip--; next} on' d.dem; }; col | awk '{ if (\$9 < 1 || \$9 > 3) bad++ } END { exit !(NR >= 10 && bad == 0) }'"
check "explicit: the axial strain never steps back" \
    sh -c "$(declare -f section_rows); section_rows events d.dem | awk '{ if (\$5 < last) bad++; last = \$5 } END { exit bad > 0 }'"
check "explicit: axial stress = load factor (the platen's reaction) / W, lateral = axial / 4" \
    sh -c "$(declare -f section_rows); section_rows events d.dem | awk -v W=$(header_value box_width a.dem) '{ d1 = \$3 - \$2 / W; d2 = \$4 - \$3 / 4; s = \$3 < 0 ? -\$3 : \$3; if (d1 * d1 > (1e-12 * s) ^ 2 || d2 * d2 > (1e-12 * s) ^ 2) bad++ } END { exit !(NR > 0 && bad == 0) }'"
section_rows frames d.dem | tail -1 >lastframe.txt
check "frames: the last frame's u_top is -axial strain x H (the total displacement)" \
    awk -v H="$H" '{ d = $6 + $4 * H; if (d < 0) d = -d; exit !(NF >= 8 && d <= 1e-12 * H) }' lastframe.txt
check "frames: one every 5 events, and the peak and last" \
    test "$(section_count d.dem frames)" -ge "$(( $(section_count d.dem events) / 5 ))"
mkdir -p cs
"$BIN/crack-stats" --out cs d.dem >/dev/null 2>cs.err
check "crack-stats reads an explicit run" test $? = 0

# 6. deterministic: the same command, the same bytes
"$BIN/load-step" $X --explicit-rate 1e-5 --until-strain 0.008 --frames-every 5 --stats=d.stats \
    a.dem >d2.dem
check "the same command gives the same bytes" cmp -s d.dem d2.dem

# 7. the frictional model: Coulomb contacts on the same law, to the strain
"$BIN/assemble" --model frictional sp.dem >fr.dem
"$BIN/load-step" $X --explicit-rate 1e-5 --until-strain 0.01 --frames-every 0 --stats=fr.stats \
    fr.dem >fr.run
rc=$?
check "frictional: exit 0 at the strain, with failures" \
    test "$rc" = 0 -a "$(stat_of stop fr.stats)" = strain -a "$(stat_of events fr.stats)" -gt 0
