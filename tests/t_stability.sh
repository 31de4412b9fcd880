# SPDX-License-Identifier: GPL-2.0-or-later
# load-step --stability-every (issue 14 item 0; docs/MODEL-stability.md,
# "Stability of the damaged skeleton").  A column built by hand: a pyramid
# of three bonded grains (the base, stiff: Kn 1e4) carries a fourth grain
# on its top, loaded by the top platen and held sideways only by a soft
# wall spring k to the left wall.  The top grain is an inverted pendulum:
#  - branch terms (the normal force's branch rotation only): it turns about
#    the base grain's centre, P_cr = k D (D = 1.01, the centre distance);
#  - full terms (the material points of the contact point stay glued): it
#    turns about the contact point, P_cr the small root of
#    (2/D - lb/D^2) P^2 - (Ks + k) P + k Ks lb = 0 (lb = 0.505, Ks = 2e4),
#    about k lb.
# The base is not rigid: the deviation is O(k / 1e4) (measured 2.4e-5 and
# 9.2e-6 relative at k = 0.0194, ten times those at 10 k); tolerance 5e-5.
. "$TESTS/lib.sh"

column() { # column W1: the stream with the soft spring of width W1 (k = 200 W1 / 0.515)
    awk -v W1="$1" 'BEGIN {
      r = 0.5; g = 0.01; D = 2 * r + g
      xa = r + g; ya = r + g; xb = xa + D; x2 = (xa + xb) / 2; y2 = ya + sqrt(D * D - (D / 2) ^ 2)
      y3 = y2 + D; H = y3 + r + g; Wb = xb + r + g
      printf "DEMSTREAM 1 text\nbox_width %.17g\nbox_height %.17g\nunits mm\nseed 1\n", Wb, H
      printf "history pack 0.1.0\ncement_ratio 1\nl_min 0.005\nhistory cement 0.1.0\nend_header\n"
      printf "section grains 4\nid\tx\ty\tr\ni\tf\tf\tf\n"
      printf "0\t%.17g\t%.17g\t%g\n1\t%.17g\t%.17g\t%g\n", xa, ya, r, xb, ya, r
      printf "2\t%.17g\t%.17g\t%g\n3\t%.17g\t%.17g\t%g\n", x2, y2, r, x2, y3, r
      printf "section bonds 10\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n"
      split("0 1|0 2|1 2|0 -1|1 -1|0 -3|1 -4|2 3|3 -2", p, "|")
      for (i = 1; i <= 9; i++) { split(p[i], e, " "); printf "%d\t%d\t%d\t0.5\t%g\t%g\n", i - 1, e[1], e[2], g, g }
      printf "9\t3\t-3\t%g\t%.17g\t%.17g\nend_stream\n", W1, x2 - r, x2 - r }'
}
# analytic TERMS K: the critical load of the pendulum on a rigid base
analytic() {
    awk -v t="$1" -v k="$2" 'BEGIN { D = 1.01; lb = 0.505; ks = 20000
      if (t == "branch") { printf "%.17g\n", D * k; exit }
      A = 2 / D - lb / D ^ 2; B = ks + k; C = k * ks * lb
      printf "%.17g\n", (B - sqrt(B * B - 4 * A * C)) / (2 * A) }'
}
first_event() { "$BIN/dem-cat" --section events "$1" | awk -F'\t' -v c="$2" 'NR==2{print $c}'; }

for W in 0.00005 0.0005; do
    column $W | "$BIN/assemble" --ratio 1e6 >col$W.dem
    k=$("$BIN/dem-cat" --section springs col$W.dem | awk -F'\t' '$1==9{print $3}')
    for t in full branch; do
        "$BIN/load-step" --stability-every 1 --stability-terms $t --events 2 --stats col$W.dem \
            >l$t$W.dem 2>s$t$W.txt
        check "column W1 $W $t: load-step exits 0" test $? -eq 0
        mu=$(first_event l$t$W.dem 2)
        a=$(analytic $t "$k")
        echo "# W1 $W $t: k $k mu $mu analytic $a"
        echo "$mu $a" >>rel$t.txt
        check "column W1 $W $t: first event is a loss of stability (mode 4) of the top grain" \
            test "$(first_event l$t$W.dem 9) $(first_event l$t$W.dem 8)" = "4 3"
        [ $W = 0.00005 ] && check "column W1 $W $t: at the analytic load $a to 5e-5 ($mu)" \
            close_rel "$mu" "$a" 5e-5
        second=$("$BIN/dem-cat" --section events l$t$W.dem | awk -F'\t' 'NR==3{print $2, $9}')
        check "column $W $t: the element nearest failure follows at the stability load ($second)" \
            test "$second" = "$mu 1"
        check "column $W $t: stats count one stability event" \
            test "$(stat_of stability_events s$t$W.txt)" = 1
    done
done
for t in full branch; do
    # the deviation from the rigid-base value shrinks with k / k_base: a base effect
    r=$(awk '{d[NR]=($1-$2)/$2} END{print d[2]/d[1]}' rel$t.txt)
    check "column $t: deviation x10 with 10 x k (ratio $r)" awk -v r="$r" 'BEGIN{exit !(r > 9 && r < 11)}'
done
# without the check, no stability event: the first event is a failure far above
"$BIN/load-step" --events 1 col0.00005.dem >off.dem
check "column without --stability-every: first event is a failure (mode $(first_event off.dem 9))" \
    test "$(first_event off.dem 9)" != 4
check "... at a load factor above the stability limit" \
    awk -v a="$(first_event off.dem 2)" -v b="$(first_event lfull0.00005.dem 2)" 'BEGIN{exit !(a > 10 * b)}'

# A default run is unchanged, and --stability-every 0 is the default.
"$BIN/pack" --seed 3 | "$BIN/cement" | "$BIN/assemble" >a3.dem
"$BIN/load-step" --until-post-peak 0.5 --stats a3.dem >d.dem 2>d.txt
"$BIN/load-step" --until-post-peak 0.5 --stability-every 0 a3.dem >z.dem
grep -v '^history load-step' d.dem >d.nohist
grep -v '^history load-step' z.dem >z.nohist
check "--stability-every 0: identical to the default but for the history line" cmp -s d.nohist z.nohist
check "... which names the option" sh -c "grep -q '^history load-step.*--stability-every 0' z.dem"
check "default stats: no stability lines" sh -c "! grep -q stability d.txt"

# Seed 1 under the paper's rules: the prototype of issue 14 (transverse
# term only) gave lambda mu = 370 at the peak (the state of event 103)
# and 63 at event 140; --stability-every N with --events N+1 checks the
# state of event N+1 of the run without the check.
"$BIN/pack" --seed 1 | "$BIN/cement" | "$BIN/assemble" >a1.dem
for p in "102 370" "139 63"; do
    set -- $p
    "$BIN/load-step" --stability-every $1 --stability-multiplier --stability-terms transverse \
        --events $(($1 + 1)) --stats a1.dem >/dev/null 2>p$1.txt
    mu=$(stat_of stability_last_mu p$1.txt)
    check "seed 1, state of event $(($1 + 1)), transverse: mu $mu = the prototype's $2 (3 digits)" \
        close_rel "$mu" "$2" 0.005
done

# The check's default test of positive definiteness (LL', stopped at the
# first non-positive pivot) against the reference (no negative pivot of
# LDL'): in exact arithmetic they decide alike, so seed 1 gives the same
# events (elements and modes identical, load factors to 1e-6 relative, the
# bracket of the multiplier) with stability events among them.
for t in cholesky inertia; do
    "$BIN/load-step" --stability-every 1 --stability-test $t --events 300 --frames-every 0 \
        --stats a1.dem >pd$t.dem 2>pd$t.txt
    check "seed 1, --stability-test $t: exits 0" test $? -eq 0
    "$BIN/dem-cat" --section events pd$t.dem >pd$t.tsv
done
check "seed 1: the same number of events either way" \
    test "$(wc -l <pdcholesky.tsv)" = "$(wc -l <pdinertia.tsv)"
nst=$(stat_of stability_events pdcholesky.txt)
check "seed 1: stability events among them ($nst)" test "$nst" -gt 10
cmpres=$(paste pdcholesky.tsv pdinertia.tsv | awk -F'\t' 'NR > 1 {
    if ($8 != $20 || $9 != $21) bad++
    r = ($2 - $14) / $14; if (r < 0) r = -r; if (r > w) w = r }
    END { printf "%d %.3g", bad, w }')
check "seed 1: elements and modes identical (differences, worst load factor: $cmpres)" \
    test "${cmpres%% *}" = 0
check "seed 1: load factors equal to 1e-6 relative ($cmpres)" \
    awk -v w="${cmpres#* }" 'BEGIN{exit !(w <= 1e-6)}'
fc=$(stat_of stability_factorizations pdcholesky.txt)
fi=$(stat_of stability_factorizations pdinertia.txt)
check "seed 1: LL' with the modes by LOBPCG needs fewer factorizations ($fc) than the reference ($fi)" \
    test "$fc" -lt "$fi"

# crack-stats and flow read a run with stability events; those are no cracks.
"$BIN/load-step" --stability-every 1 --until-post-peak 0.3 --stats a3.dem >s3.dem 2>s3.txt
ns=$(stat_of stability_events s3.txt)
ne=$(stat_of events s3.txt)
check "seed 3: the run has stability events ($ns of $ne)" test "$ns" -gt 0
mkdir -p cs
"$BIN/crack-stats" --out cs s3.dem
check "crack-stats reads it (exit 0)" test $? -eq 0
cr=$(awk -F'\t' '$1=="cracks"{print $2}' cs/summary.tsv)
check "crack-stats: cracks = events - stability events ($cr = $ne - $ns)" test "$cr" -eq $((ne - ns))
"$BIN/flow" s3.dem >/dev/null
check "flow reads it (exit 0)" test $? -eq 0

# Bad values: exit 2, a message, empty stdout.
expect_fail 2 "--stability-every" "$BIN/load-step" --stability-every -1 a3.dem
expect_fail 2 "--stability-every" "$BIN/load-step" --stability-every often a3.dem
expect_fail 2 "--stability-every" "$BIN/load-step" --stability-every 1.5 a3.dem
expect_fail 2 "--stability-terms" "$BIN/load-step" --stability-every 1 --stability-terms all a3.dem
expect_fail 2 "need the stability check" "$BIN/load-step" --stability-terms branch a3.dem
expect_fail 2 "need the stability check" "$BIN/load-step" --stability-multiplier a3.dem
expect_fail 2 "--stability-next" "$BIN/load-step" --stability-every 1 --stability-next first a3.dem
expect_fail 2 "need the stability check" "$BIN/load-step" --stability-next mode a3.dem
expect_fail 2 "--stability-test" "$BIN/load-step" --stability-every 1 --stability-test lu a3.dem
expect_fail 2 "need the stability check" "$BIN/load-step" --stability-test inertia a3.dem

# --stability-next mode: the column's pendulum mode fails an element of its own (the soft
# wall spring or the hinge bond 7), at the stability load
"$BIN/load-step" --stability-every 1 --stability-next mode --events 2 col0.00005.dem >nm.dem
el=$("$BIN/dem-cat" --section events nm.dem | awk -F'\t' 'NR==3{print $8}')
check "--stability-next mode: the column's next damage is bond 9 or 7 (got $el)" \
    sh -c "test '$el' = 9 -o '$el' = 7"
check "... at the stability load" test "$(first_event nm.dem 2)" = \
    "$("$BIN/dem-cat" --section events nm.dem | awk -F'\t' 'NR==3{print $2}')"
# with an interval, the last mode's bound is checked at every event between
"$BIN/load-step" --stability-every 50 --until-post-peak 0.05 --post-peak-window 100 --stats a3.dem >n50.dem 2>n50.txt
check "--stability-every 50: checks triggered by the last mode's bound ($(stat_of stability_mode_triggers n50.txt))" \
    test "$(stat_of stability_mode_triggers n50.txt)" -gt 0
