# SPDX-License-Identifier: GPL-2.0-or-later
# calibrate runs the tools' modules (issue 32, item 5; lib/modules.h): its
# tests are the pipeline a user types, with the same checks.  A per-seed
# test of calibrate is byte for byte the tools run by hand (the unconfined
# test's every event, the undeformed k0), and a rule of assemble /
# load-step that calibrate's private pipeline used to skip (a confinement
# above EVENT_CONFINEMENT_MAX, reached by the confined test of a strong
# material) now refuses calibrate too, as it refuses the tools.  A stream
# header platen_bond_scale outside [1, 1024] (the glued end caps' key) is
# bad input.
. "$TESTS/lib.sh"
C="$BIN/calibrate"
printf 'demrock-material 1\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' > table2.txt
"$C" --predict table2.txt --grains 300 --seeds 1 --out o > p.tsv
check "calibrate --predict, 1 seed: exit 0" test $? -eq 0
# the unconfined test by hand: the same packing, cement, material and stop rule
"$BIN/pack" --grains 300 --seed 1 | "$BIN/cement" > sp.dem
"$BIN/assemble" --loading uniaxial-axial --E 200 --G 400 --Ct 10 --Cs 20 --Cg 80 sp.dem > as.dem
"$BIN/load-step" --until-post-peak 0.5 --frames-every 0 as.dem > ls.dem
"$BIN/dem-cat" --section events ls.dem |
    awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next}
        {printf "%s\t%.17g\t%.17g\t%.17g\n", $c["event"], $c["axial_stress"], $c["axial_strain"], $c["lateral_strain"]}' > hand.tsv
awk -F'\t' '$1==1 && $2=="unconfined" {print $3"\t"$4"\t"$5"\t"$6}' o/curves.tsv > cal.tsv
check "the unconfined test is the tools by hand: every event's stress and strains, bit for bit ($(wc -l < hand.tsv) events)" \
    sh -c 'test -s hand.tsv && cmp -s hand.tsv cal.tsv'
# k0 by hand: one event, then flow (c_r = 1, Table 2 has no units)
"$BIN/load-step" --until-post-peak 0.5 --frames-every 0 --events 1 as.dem | "$BIN/flow" --direction y > fl.dem
k_hand=$("$BIN/dem-cat" --section permeability fl.dem | awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next} $c["frame"]==0{printf "%.17g", $c["kyy"]}')
k_cal=$(awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next} {printf "%.17g", $c["k0"]}' o/seeds.tsv)
check "k0 is flow's k_yy of the undeformed specimen by hand, bit for bit ($k_cal)" test -n "$k_hand" -a "$k_hand" = "$k_cal"

# a confinement above 1e12 model units: assemble refuses it, and now calibrate's confined test too
printf 'demrock-material 1\nE 200\nG 400\nCt 1e14\nCs 2e14\nCg 8e14\n' > strong.txt
expect_fail 2 "above 1e+12 model stress units" "$BIN/assemble" --loading confined --confinement 2e12 sp.dem
expect_fail 2 "seed 1, confined test: assemble refuses it: --confinement 6439731991347.22: above 1e+12 model stress units" \
    "$C" --predict strong.txt --confined --grains 300 --seeds 1
"$C" --predict strong.txt --grains 300 --seeds 1 > strong.tsv
check "... the same material without --confined runs (the refusal is the confinement's)" test $? -eq 0

# the glued end caps' header key, out of its range: bad input of the bonds' reader
for v in 0.5 2000; do
    sed "s/^end_header\$/platen_bond_scale $v\nend_header/" as.dem > glued$v.dem
    expect_fail 1 "header platen_bond_scale $v is not in [1, 1024]" "$BIN/load-step" glued$v.dem
done
expect_fail 1 "header platen_bond_scale 0.5 is not in [1, 1024]" "$BIN/assemble" glued0.5.dem
