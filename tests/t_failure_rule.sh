# SPDX-License-Identifier: GPL-2.0-or-later
# One rule for what a failure is (issue 28 item 1): a tensile, shear or grain
# event (bond_mode_is_crack, the rule of records.c and crack-stats); a contact
# event (mode 5, a side-dependent bond crossing dn = 0) and a loss of
# stability (mode 4) are events, not failures.  The post-peak stop, the
# peak, a path stage's own peak and the first-failure fraction of
# load-step follow it, so its peak is crack-stats' peak.
. "$TESTS/lib.sh"
# events of a stream as "event load_factor mode"
ev() { "$BIN/dem-cat" --section events "$1" | awk -F'\t' 'NR>1{print $1, $2, $9}'; }
crack() { [ "$1" -ge 1 ] && [ "$1" -le 3 ]; }

"$BIN/pack" --seed 7 | "$BIN/cement" >c7.dem

# 1. the issue's case: constant confinement 1, --until-post-peak 0.5.  Before
# the fix the run stopped at event 19, a contact event at load factor 0.08,
# after a "peak" of 43.6; the specimen carries 71.8.
"$BIN/assemble" --loading confined --confinement 1 c7.dem >conf.dem
"$BIN/load-step" --until-post-peak 0.5 --stats=conf.stats conf.dem >conf.out.dem
ev conf.out.dem >conf.ev
last_mode=$(tail -1 conf.ev | cut -d' ' -f3)
peak=$(stat_of peak_load_factor conf.stats)
ncontact=$(awk '$3==5' conf.ev | wc -l)
check "confined: the run has contact events ($ncontact)" test "$ncontact" -gt 0
check "confined: the post-peak stop is at a failure (last event's mode $last_mode)" crack "$last_mode"
check "confined: the peak is 71.8 (one before the fix: 43.6), got $peak" close_rel "$peak" 71.7716 1e-4
check "confined: the last event is at or below 0.5 x peak" \
    awk -v l="$(tail -1 conf.ev | cut -d' ' -f2)" -v p="$peak" 'BEGIN{exit !(l <= 0.5 * p)}'
pm=$(awk -v e="$(stat_of peak_event conf.stats)" '$1==e{print $3}' conf.ev)
check "confined: the peak event is a failure (mode $pm)" crack "$pm"
"$BIN/crack-stats" --out cs-conf --stats conf.out.dem 2>cs-conf.stats
check "confined: load-step's peak event is crack-stats' ($(stat_of peak_event conf.stats))" \
    test "$(stat_of peak_event conf.stats)" = "$(stat_of peak_event cs-conf.stats)"
# the first-failure fraction is that of the first failure, not of the first event
f1=$(awk '$3>=1 && $3<=3{print $2; exit}' conf.ev)
check "confined: first_failure_load_fraction is the first failure's load over the peak" \
    close_rel "$(stat_of first_failure_load_fraction conf.stats)" "$(awk -v a="$f1" -v p="$peak" 'BEGIN{printf "%.17g", a/p}')" 1e-12
# no post-peak stop happens after a fall of contact events alone: every
# failure after the last peak and before the end is above 0.5 x peak
check "confined: no failure before the last event is at or below 0.5 x peak after the peak" \
    awk -v e="$(stat_of peak_event conf.stats)" -v p="$peak" -v n="$(wc -l <conf.ev)" \
    '$1>e && $1<n && $3>=1 && $3<=3 && $2<=0.5*p{bad++} END{exit bad>0}' conf.ev

# 2. a path's stage with its own peak (make lab-path's last stage): it ends
# at the failures' fall, not at a contact event after one failure
printf 'kind\tuntil\ttarget\nhydrostatic\tstress\t1\naxial\tnone\t-\n' >path.tsv
"$BIN/assemble" --loading biaxial c7.dem >bi.dem
"$BIN/load-step" --path path.tsv --until-post-peak 0.5 --stats=path.stats bi.dem >path.out.dem
ev path.out.dem >path.ev
nf=$(awk '$3>=1 && $3<=3' path.ev | wc -l)
check "path: the failure stage runs to the fall of the failures (failures $nf > 20; 19 events before the fix)" \
    test "$nf" -gt 20
check "path: its last event is a failure" crack "$(tail -1 path.ev | cut -d' ' -f3)"
check "path: the peak is the confined run's (the same loading after the hydrostatic stage)" \
    close_rel "$(stat_of peak_load_factor path.stats)" "$peak" 1e-6

# 3. the frictional model, whose losses of stability (mode 4) come before
# the failure they cap at the same load factor: the peak is the failure's
"$BIN/pack" --seed 2 | "$BIN/cement" | "$BIN/assemble" --model frictional --ratio 4 >f2.dem
"$BIN/load-step" --until-post-peak 0.5 --stats=f2.stats f2.dem 2>/dev/null >f2.out.dem
ev f2.out.dem >f2.ev
check "frictional: the run has stability events" test "$(awk '$3==4' f2.ev | wc -l)" -gt 0
pm=$(awk -v e="$(stat_of peak_event f2.stats)" '$1==e{print $3}' f2.ev)
check "frictional: the peak event is a failure, not the stability event before it (mode $pm)" crack "$pm"
"$BIN/crack-stats" --out cs-f2 --stats f2.out.dem 2>cs-f2.stats
check "frictional: load-step's peak event and load are crack-stats'" \
    test "$(stat_of peak_event f2.stats)" = "$(stat_of peak_event cs-f2.stats)" -a \
    "$(close_rel "$(stat_of peak_load_factor f2.stats)" "$(stat_of peak_load_factor cs-f2.stats)" 1e-6 && echo y)" = y
check "frictional: the last event is a failure" crack "$(tail -1 f2.ev | cut -d' ' -f3)"
