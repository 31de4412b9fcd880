# SPDX-License-Identifier: GPL-2.0-or-later
# The band's kinematics in crack-stats (issue 25 item 2; docs/MODEL-cracks.md
# "The band's kinematics") on hand-made streams (fixtures/band_blocks_gen.awk):
# a band of cracks at 30 deg to the load axis with a rigid-block motion
# across it, the same cracks with the blocks moved apart across the band
# (opening, no slip), an axial split, half a band, uniform cracks; and each
# bad value of the new options (exit 2, the message, empty stdout).
# Tolerances: the --stats numbers have 9 significant digits, so the slip
# ratio and the angle are checked to 1e-8 here (tests/unit_cracks.c checks
# the doubles to 1e-9).
. "$TESTS/lib.sh"
CS="$BIN/crack-stats"
gen() { awk "$@" -f "$FIXTURES/band_blocks_gen.awk"; }

# ---- a band at 30 deg to the load: slip 0.002 mm along it, opening 0.0005 mm
gen -v phi=60 -v slip=0.002 -v open=0.0005 > band.dem
"$CS" --out t --stats band.dem >out.txt 2>st.txt
check "exit 0, nothing on stdout" test $? -eq 0 -a ! -s out.txt
check "band of cracks at 30 deg to the load axis: band_angle $(stat_of band_angle st.txt) (1e-8)" \
    close_rel "$(stat_of band_angle st.txt)" 30 1e-8
check "slip of the imposed motion: band_slip $(stat_of band_slip st.txt) = 0.002 (1e-8)" \
    close_rel "$(stat_of band_slip st.txt)" 0.002 1e-8
check "opening of the imposed motion: band_opening $(stat_of band_opening st.txt) = 0.0005 (1e-8)" \
    close_rel "$(stat_of band_opening st.txt)" 0.0005 1e-8
check "band_slip_ratio $(stat_of band_slip_ratio st.txt) = 4, the imposed one (1e-8)" \
    close_rel "$(stat_of band_slip_ratio st.txt)" 4 1e-8
check "motion from the peak frame 1 to the last frame 2" \
    test "$(stat_of band_motion_frame_from st.txt) $(stat_of band_motion_frame_to st.txt)" = "1 2"
check "significant: all 60 cracks in the densest strip, p = 1/200 at 199 trials" \
    test "$(stat_of band_strip_max st.txt) $(stat_of band_p_value st.txt) $(stat_of band_significant st.txt)" = "60 0.005 1"
check "crosses the specimen, left side to right side, coverage 1" \
    test "$(stat_of band_crosses st.txt) $(stat_of band_ends st.txt) $(stat_of band_coverage st.txt)" = "1 left-right 1"
check "class: band" test "$(stat_of band_class st.txt)" = band
kv() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
check "summary.tsv holds the same class, slip ratio and p-value" \
    test "$(kv band_class t/summary.tsv) $(kv band_slip_ratio t/summary.tsv) $(kv band_p_value t/summary.tsv)" = "band $(stat_of band_slip_ratio st.txt) 0.005"
check "summary.tsv: the band keys come last (band_trials .. band_class)" \
    test "$(awk -F'\t' '$1=="box_height"{b=NR} $1=="band_trials"{t=NR} END{print (t==b+1), NR}' t/summary.tsv)" = "1 $(awk 'END{print NR}' t/summary.tsv)"

# ---- the same cracks, the blocks moved apart across the band: opening, no slip
gen -v phi=60 -v slip=0 -v open=0.001 > open.dem
"$CS" --stats open.dem 2>so.txt
check "opening without slip: band_slip_ratio $(stat_of band_slip_ratio so.txt) < 1e-9, class $(stat_of band_class so.txt) = split" \
    awk -v r="$(stat_of band_slip_ratio so.txt)" -v c="$(stat_of band_class so.txt)" 'BEGIN{exit !(r < 1e-9 && c == "split")}'
# an axial split: cracks along the load axis, the sides pulled apart laterally
gen -v phi=90 -v slip=0 -v open=0.001 > axial.dem
"$CS" --stats axial.dem 2>sa.txt
check "axial split: band_angle $(stat_of band_angle sa.txt), bottom to top, class split" \
    test "$(stat_of band_angle sa.txt) $(stat_of band_ends sa.txt) $(stat_of band_class sa.txt)" = "0 bottom-top split"
# half a band: significant and sliding, but not across the specimen
gen -v phi=60 -v half=1 > half.dem
"$CS" --stats half.dem 2>sh.txt
check "half a band: coverage $(stat_of band_coverage sh.txt) < 0.8, class partial" \
    test "$(stat_of band_crosses sh.txt) $(stat_of band_class sh.txt)" = "0 partial"
# no frames with displacements: no motion, an inclined band is undetermined
awk '/^section frames/{exit} {print} END{print "end_stream"}' band.dem > noframes.dem
"$CS" --stats noframes.dem 2>sn.txt
check "no frames: band_slip_ratio empty, frames -1, class undetermined" \
    test "[$(stat_of band_slip_ratio sn.txt)] $(stat_of band_motion_frame_from sn.txt) $(stat_of band_class sn.txt)" = "[] -1 undetermined"

# ---- uniformly random cracks: not significant
gen -v uniform=1 -v npost=200 > uniform.dem
"$CS" --stats uniform.dem 2>su.txt
check "uniform cracks: p-value $(stat_of band_p_value su.txt) > 0.01, not significant, class none" \
    awk -v p="$(stat_of band_p_value su.txt)" -v s="$(stat_of band_significant su.txt)" -v c="$(stat_of band_class su.txt)" \
        'BEGIN{exit !(p > 0.01 && s == 0 && c == "none")}'
"$CS" --stats uniform.dem 2>su2.txt
check "the same seed, the same p-value" test "$(stat_of band_p_value su.txt)" = "$(stat_of band_p_value su2.txt)"
"$CS" --stats --band-trials 399 --band-seed 7 uniform.dem 2>su3.txt
check "399 trials, seed 7: stopped at the 10th set as dense, after $(stat_of band_trials_run su3.txt): p = 10 / that = $(stat_of band_p_value su3.txt) > 0.01" \
    awk -v p="$(stat_of band_p_value su3.txt)" -v l="$(stat_of band_trials_run su3.txt)" 'BEGIN{exit !(l < 399 && p > 0.01 && p - 10 / l < 1e-8 && 10 / l - p < 1e-8)}'
check "the band: all 199 sets drawn (none as dense), p = 1/200" test "$(stat_of band_trials_run st.txt) $(stat_of band_p_value st.txt)" = "199 0.005"
"$CS" --stats --band-trials 0 band.dem 2>s0.txt
check "--band-trials 0: no p-value, significance empty, the class without it (band)" \
    test "[$(stat_of band_p_value s0.txt)][$(stat_of band_significant s0.txt)] $(stat_of band_class s0.txt)" = "[][] band"
"$CS" --stats --band-alpha 0.001 band.dem 2>sa1.txt
check "--band-alpha 0.001 below the smallest p of 199 trials: not significant, none" \
    test "$(stat_of band_significant sa1.txt) $(stat_of band_class sa1.txt)" = "0 none"

# ---- bad values of the new options: exit 2, the message, empty stdout
expect_fail 2 "bad value for --band-trials: -1 is outside [0, 100000]" "$CS" --stats --band-trials -1 band.dem
expect_fail 2 "bad value for --band-trials: '1.5' is not an integer" "$CS" --stats --band-trials 1.5 band.dem
expect_fail 2 "bad value for --band-trials: 100001 is outside [0, 100000]" "$CS" --stats --band-trials 100001 band.dem
expect_fail 2 "bad value for --band-trials: 'x' is not an integer" "$CS" --stats --band-trials x band.dem
expect_fail 2 "bad value for --band-seed: -1 is outside [0, 1e+09]" "$CS" --stats --band-seed -1 band.dem
expect_fail 2 "bad value for --band-seed: '2.5' is not an integer" "$CS" --stats --band-seed 2.5 band.dem
expect_fail 2 "bad value for --band-seed: 2000000000 is outside [0, 1e+09]" "$CS" --stats --band-seed 2000000000 band.dem
expect_fail 2 "bad value for --band-alpha: 0 is outside [1e-09, 0.5]" "$CS" --stats --band-alpha 0 band.dem
expect_fail 2 "bad value for --band-alpha: 0.6 is outside [1e-09, 0.5]" "$CS" --stats --band-alpha 0.6 band.dem
expect_fail 2 "bad value for --band-alpha: 'nan' is not a finite number" "$CS" --stats --band-alpha nan band.dem
expect_fail 2 "bad value for --band-alpha: 'x' is not a finite number" "$CS" --stats --band-alpha x band.dem
