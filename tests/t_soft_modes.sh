# SPDX-License-Identifier: GPL-2.0-or-later
# Issue 18, item 1: a grain with no load on it must not move and spin.
# On `pack --seed 7` grain 0 sits on the left platen held by its wall bond
# (a normal spring only) and one bond to grain 2 within 6 deg of the
# platen normal: three springs whose directions nearly leave (uy, theta)
# free.  Before the fix it travelled 6.05 x the platen displacement and
# turned by 0.48 rad at the first event (no failure applied yet).  assemble
# now prunes a grain whose support's geometric conditioning is below
# --mechanism-tol (default 1e-2; grain 0: 1.46e-3, grain 15: 3.63e-3), and
# load-step reports the grain motion and warns above MECH_MOTION_WARN = 2.
. "$TESTS/lib.sh"

"$BIN/pack" --seed 7 | "$BIN/cement" >c7.dem
"$BIN/assemble" --stats <c7.dem >a7.dem 2>as.txt
check "seed 7: two grains pruned by the conditioning rule" \
    test "$(stat_of mechanisms_conditioning as.txt)" = 2
status0=$("$BIN/dem-cat" --section skeleton a7.dem | awk -F'\t' '$1==0{print $3}')
status15=$("$BIN/dem-cat" --section skeleton a7.dem | awk -F'\t' '$1==15{print $3}')
check "seed 7: grains 0 and 15 are mechanisms (status 2)" test "$status0$status15" = 22
check "seed 7: header key mechanism_tol written" \
    test "$("$BIN/dem-cat" --header mechanism_tol a7.dem)" = 0.01

"$BIN/load-step" --until-post-peak 0.5 --stats <a7.dem >l7.dem 2>ls.txt
check "seed 7: no soft-mode warning" sh -c '! grep -q "soft mode" ls.txt'
# no grain of the intact skeleton travels more than the bound (measured
# 0.999, and 0.81 for the surface travel by rotation)
d=$(stat_of first_grain_displacement_ratio ls.txt)
t=$(stat_of first_grain_turn_ratio ls.txt)
check "seed 7: first-event grain displacement <= 2 x platen ($d)" awk -v v="$d" 'BEGIN{exit !(v > 0 && v <= 2)}'
check "seed 7: first-event grain surface turn <= 2 x platen ($t)" awk -v v="$t" 'BEGIN{exit !(v > 0 && v <= 2)}'
# frame 1 of the displacements: grain 0 holds still (pruned: zero)
u0=$("$BIN/dem-cat" --section displacements l7.dem | awk -F'\t' '$1==1 && $2==0{print $3, $4, $5}')
check "seed 7: grain 0 has zero displacement in frame 1 ($u0)" test "$u0" = "0 0 0"
# every load-bearing grain of frame 1 within the bound of the platen's travel
awk_max=$("$BIN/dem-cat" --section frames l7.dem | awk -F'\t' '$1==1{p=($6<0?-$6:$6); q=($8<0?-$8:$8); print (p>q?p:q)}')
far=$("$BIN/dem-cat" --section displacements l7.dem | awk -F'\t' -v p="$awk_max" '$1==1{d=sqrt($3*$3+$4*$4); if (d > 2*p) n++} END{print n+0}')
check "seed 7: no grain of frame 1 travels above 2 x the platen ($far)" test "$far" = 0

# The rule before (--mechanism-tol 0) keeps the soft mode, and load-step says so.
"$BIN/assemble" --mechanism-tol 0 --stats <c7.dem >o7.dem 2>os.txt
check "--mechanism-tol 0: no grain pruned by conditioning" \
    test "$(stat_of mechanisms_conditioning os.txt)" = 0
check "--mechanism-tol 0: no mechanism_tol key (stream as before)" \
    sh -c "! grep -q '^mechanism_tol ' o7.dem"
"$BIN/load-step" --until-post-peak 0.5 --stats <o7.dem >/dev/null 2>lo.txt
check "--mechanism-tol 0: the soft mode is warned about" grep -q "soft mode of the intact skeleton" lo.txt
d=$(stat_of first_grain_displacement_ratio lo.txt)
check "--mechanism-tol 0: grain 0 travels 6.05 x the platen ($d)" close_rel "$d" 6.05 0.01

# The pruned grains carry no load of consequence: seed 1 (7 grains pruned
# as linkages) keeps its events and its peak load factor (to 1e-12 measured).
"$BIN/pack" --seed 1 | "$BIN/cement" >c1.dem
"$BIN/assemble" <c1.dem | "$BIN/load-step" --until-post-peak 0.5 --stats >/dev/null 2>n1.txt
"$BIN/assemble" --mechanism-tol 0 <c1.dem | "$BIN/load-step" --until-post-peak 0.5 --stats >/dev/null 2>o1.txt
check "seed 1: same event count with and without the rule" \
    test "$(stat_of events n1.txt)" = "$(stat_of events o1.txt)"
check "seed 1: same peak load factor to 1e-9" \
    close_rel "$(stat_of peak_load_factor n1.txt)" "$(stat_of peak_load_factor o1.txt)" 1e-9

# A linkage: at 1100 grains, seed 3, the chain wall-1059-1080-1081-1082 of
# minimally supported grains travelled 424 x the platen at the first event
# (grain 1081 turned by 40 rad); the Maxwell count prunes it.
"$BIN/pack" --grains 1100 --seed 3 | "$BIN/cement" >c3.dem
"$BIN/assemble" --stats <c3.dem 2>a3.txt | "$BIN/load-step" --events 3 --stats >l3.dem 2>l3.txt
check "1100 grains seed 3: linkage grains pruned ($(stat_of mechanisms_linkage a3.txt))" \
    test "$(stat_of mechanisms_linkage a3.txt)" -gt 0
st=$("$BIN/dem-cat" --section skeleton <("$BIN/assemble" <c3.dem) | awk -F'\t' '$1==1059||$1==1080||$1==1081{printf "%s", $3}')
check "1100 grains seed 3: grains 1059, 1080, 1081 are mechanisms ($st)" test "$st" = 222
d=$(stat_of first_grain_displacement_ratio l3.txt)
check "1100 grains seed 3: first-event travel <= 2 x platen ($d)" awk -v v="$d" 'BEGIN{exit !(v > 0 && v <= 2)}'
"$BIN/assemble" --mechanism-tol 0 <c3.dem | "$BIN/load-step" --events 3 --stats >/dev/null 2>o3.txt
d=$(stat_of first_grain_displacement_ratio o3.txt)
check "1100 grains seed 3, rule before: 424 x ($d)" close_rel "$d" 424 0.01
check "1100 grains seed 3, rule before: warned" grep -q "soft mode of the intact skeleton" o3.txt

# Bad values exit 2 with a message and empty stdout.
expect_fail 2 "mechanism-tol" "$BIN/assemble" --mechanism-tol -1 c7.dem
expect_fail 2 "mechanism-tol" "$BIN/assemble" --mechanism-tol 0.9 c7.dem
expect_fail 2 "mechanism-tol" "$BIN/assemble" --mechanism-tol x c7.dem
# A stream whose key is out of range is bad data (exit 1), naming the key.
sed 's/^mechanism_tol .*/mechanism_tol 2/' a7.dem >bad.dem
expect_fail 1 "mechanism_tol" "$BIN/load-step" bad.dem

# Assembled again with the rule (or --contact) off, the stream loses the
# key it no longer means: load-step then rebuilds the same system.
"$BIN/assemble" <c7.dem | "$BIN/assemble" --mechanism-tol 0 >re.dem
check "re-assembled with --mechanism-tol 0: no mechanism_tol key" sh -c "! \"$BIN/dem-cat\" --format text re.dem | grep -q '^mechanism_tol '"
check "re-assembled with --mechanism-tol 0: load-step accepts it" sh -c "\"$BIN/load-step\" --events 2 re.dem >/dev/null"
"$BIN/assemble" --contact <c7.dem | "$BIN/assemble" >rc.dem
check "re-assembled without --contact: no material_contact key" sh -c "! \"$BIN/dem-cat\" --format text rc.dem | grep -q '^material_contact'"
check "re-assembled without --contact: load-step accepts it" sh -c "\"$BIN/load-step\" --events 2 rc.dem >/dev/null"
