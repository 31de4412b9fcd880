# SPDX-License-Identifier: GPL-2.0-or-later
# load-step's rules between its options and the stream (issue 28 items 5,
# 10, 11, 15, 16; lib/event_options.c, shared with calibrate): the
# --stability-* options on a frictional stream (check on by default), a
# path on a confined stream starts from its confinement or is refused, the
# load_path header whole however many stages, --confinement in MPa on a
# stream with units, and the confinement range the help gives.
. "$TESTS/lib.sh"
"$BIN/pack" --seed 7 | "$BIN/cement" >c7.dem

# item 11: on a frictional stream the check is on by default, so its options apply
"$BIN/assemble" --model frictional --ratio 4 c7.dem >fr.dem
for o in "--stability-next mode" "--stability-test inertia" "--stability-terms branch" "--stability-multiplier"; do
    "$BIN/load-step" $o --events 3 --stats=fr.st fr.dem >fr.out 2>fr.err
    check "frictional stream: $o accepted (exit $?), the check ran ($(stat_of stability_checks fr.st) checks)" \
        test "$(stat_of stability_checks fr.st)" -gt 0 -a -s fr.out
done
check "frictional stream: --stability-multiplier gives stability_min_mu" \
    sh -c '"$0" --stability-multiplier --events 3 --stats fr.dem 2>&1 >/dev/null | grep -q "^stability_min_mu"' "$BIN/load-step"
expect_fail 2 "--stability-every N, on by default for a --model frictional stream" \
    "$BIN/load-step" --stability-every 0 --stability-next mode fr.dem
"$BIN/assemble" c7.dem >bi.dem
expect_fail 2 "need the stability check" "$BIN/load-step" --stability-test inertia bi.dem

# item 5: a path on a --loading confined stream starts from its confinement
"$BIN/assemble" --loading confined --confinement 1 c7.dem >conf.dem
printf 'kind\tuntil\ttarget\naxial\tnone\t-\n' >p0.tsv
expect_fail 2 "p0.tsv: the path starts from axial 0, lateral 0, not from the stream's confinement 1" \
    "$BIN/load-step" --path p0.tsv conf.dem
printf 'kind\tuntil\ttarget\nhold\t1\t1\naxial\tnone\t-\n' >p1.tsv
"$BIN/load-step" --path p1.tsv --until-post-peak 0.5 conf.dem >p1.out
"$BIN/load-step" --until-post-peak 0.5 conf.dem >c1.out
check "confined + path from hold 1 1: header load_path and loading_confinement say what ran" \
    test "$("$BIN/dem-cat" --header load_path p1.out)" = "hold:1:1;axial:none:0" -a \
    "$("$BIN/dem-cat" --header loading_confinement p1.out)" = 1
check "confined + path from hold 1 1: the events are those of the confined run" \
    cmp -s <("$BIN/dem-cat" --section events p1.out) <("$BIN/dem-cat" --section events c1.out)
a3=$("$BIN/dem-cat" --section events p1.out | awk -F'\t' 'NR==2{print $4}')
check "confined + path: the lateral stress is held at 1 ($a3)" test "$a3" = 1

# item 10: the load_path header keeps every stage (it was cut at 4095 characters)
{ printf 'kind\tuntil\ttarget\nhold\t1\t1\n'
  for i in $(seq 1 150); do printf 'axial\tstress\t%s.123456789\nunload-axial\tstress\t1.5\n' $((i % 3 + 2)); done
  printf 'axial\tnone\t-\n'; } >long.tsv
"$BIN/load-step" --path long.tsv --events 2 conf.dem >long.out
lp=$("$BIN/dem-cat" --header load_path long.out)
check "load_path of 301 stages: 302 tokens, ${#lp} characters (> 4095), ends with the last stage" \
    test "$(echo "$lp" | awk -F';' '{print NF}')" = 302 -a "${#lp}" -gt 4095 -a "${lp##*;}" = "axial:none:0"

# item 15: --confinement in MPa on a stream with units (assemble and load-step)
printf 'stiffness_unit_gpa 0.1\nlength_unit_mm 1\n' >u.txt
"$BIN/assemble" --loading confined --confinement 5MPa --units u.txt c7.dem >u5.dem
check "assemble --confinement 5MPa with 0.1 GPa units: 0.05 model units" \
    close_rel "$("$BIN/dem-cat" --header loading_confinement u5.dem)" 0.05 1e-15
"$BIN/assemble" --loading confined --units u.txt c7.dem >u0.dem
"$BIN/load-step" --confinement 5MPa --events 3 u0.dem >u5.out
check "load-step --confinement 5MPa: loading_confinement 0.05 and the lateral stress of the events" \
    close_rel "$("$BIN/dem-cat" --section events u5.out | awk -F'\t' 'NR==2{print $4}')" 0.05 1e-15
expect_fail 2 "the stream has no units" "$BIN/load-step" --confinement 5MPa conf.dem
expect_fail 2 "the stream has no units" "$BIN/assemble" --loading confined --confinement 5MPa c7.dem
expect_fail 2 "is not a stress >= 0" "$BIN/load-step" --confinement 5GPa conf.dem
expect_fail 2 "is not a stress >= 0" "$BIN/load-step" --confinement -1 conf.dem

# item 16: the range of --confinement is what the help says and what runs
expect_fail 2 "above 1e+12 model stress units" "$BIN/assemble" --loading confined --confinement 1e300 c7.dem
expect_fail 2 "above 1e+12 model stress units" "$BIN/load-step" --confinement 1e300 conf.dem
check "assemble --confinement 1e12 (the largest) is accepted" \
    sh -c '"$0" --loading confined --confinement 1e12 "$1" >/dev/null' "$BIN/assemble" c7.dem
