# SPDX-License-Identifier: GPL-2.0-or-later
# The material travels in the stream (issue 28 items 2-4; lib/material.c
# material_to_stream, material_flow_from_stream): assemble --material writes
# flow's c_r, c_l and the units, flow uses them (and a units or material
# file's layer_thickness_mm) unless its options say otherwise, dem-cat
# --physical refuses a layer thickness flow did not use, and a second
# assemble drops the keys of the old material.
. "$TESTS/lib.sh"
hdr() { "$BIN/dem-cat" --header "$1" "$2" 2>/dev/null; }
kyy_md() { "$BIN/dem-cat" --section permeability --physical "$1" | awk -F'\t' 'NR==1{for(i=1;i<=NF;i++) if($i=="kyy_mD") c=i; next} NR==2{print $c}'; }

# item 2: the issue's case, calibrate's material through the pipeline
"$BIN/calibrate" "$FIXTURES/rocks/castlegate.rock" --seeds 1 --material cg.txt >cal.tsv
k_cal=$(stat_of k0_mD cal.tsv)
cr=$(awk '$1=="radius_factor"{print $2}' cg.txt)
"$BIN/pack" --seed 1 --grains 650 | "$BIN/cement" >c1.dem
"$BIN/assemble" --material cg.txt c1.dem >a.dem
check "assemble --material: material_radius_factor in the header ($cr)" test "$(hdr material_radius_factor a.dem)" = "$cr"
"$BIN/flow" a.dem >f.dem
check "flow: c_r of the material ($(hdr flow_radius_factor f.dem))" test "$(hdr flow_radius_factor f.dem)" = "$cr"
check "k_yy of the pipeline = calibrate's k0 for the seed ($(kyy_md f.dem) against $k_cal mD; rel 1e-9)" \
    close_rel "$(kyy_md f.dem)" "$k_cal" 1e-9
"$BIN/flow" --radius-factor 1 a.dem >f1.dem
check "flow --radius-factor 1 wins over the material's" test "$(hdr flow_radius_factor f1.dem)" = 1
"$BIN/assemble" c1.dem | "$BIN/flow" >f0.dem
check "a stream without a material: c_r 1, no material_radius_factor key (default streams unchanged)" \
    test "$(hdr flow_radius_factor f0.dem)" = 1 -a -z "$(hdr material_radius_factor f0.dem)"

# item 3: layer_thickness_mm of a units file and of a material file reaches flow
printf 'stiffness_unit_gpa 1\nlength_unit_mm 0.19\nlayer_thickness_mm 2\n' >u.txt
"$BIN/assemble" --units u.txt c1.dem | "$BIN/flow" >fu.dem
"$BIN/assemble" c1.dem | "$BIN/flow" --layer-thickness 2 >ft.dem
check "units layer_thickness_mm 2: flow_layer_thickness 2" test "$(hdr flow_layer_thickness fu.dem)" = 2
check "...and k_yy that of flow --layer-thickness 2" \
    test "$("$BIN/dem-cat" --section permeability fu.dem | cut -f2)" = "$("$BIN/dem-cat" --section permeability ft.dem | cut -f2)"
{ cat cg.txt; echo "layer_thickness_mm 2"; } >cgt.txt
"$BIN/assemble" --material cgt.txt c1.dem | "$BIN/flow" >fm.dem
check "material layer_thickness_mm 2: flow_layer_thickness 2" test "$(hdr flow_layer_thickness fm.dem)" = 2
check "...k_yy (mD) is k0 x (mean diameter / 2) (Darcy's law: k ~ 1/t; rel 1e-9)" \
    close_rel "$(kyy_md fm.dem)" "$(awk -v k="$k_cal" -v t="$(hdr flow_layer_thickness f.dem)" 'BEGIN{printf "%.17g", k*t/2}')" 1e-9
printf 'stiffness_unit_gpa 1\nlength_unit_mm 0.19\nlayer_thickness_mm 3\n' >u3.txt
expect_fail 1 "flow computed the permeability with layer thickness 2 (flow_layer_thickness), the units give 3" \
    "$BIN/dem-cat" --section permeability --physical --units u3.txt fu.dem
check "dem-cat --physical with the stream's own units (layer 2) works" test -n "$(kyy_md fu.dem)"

# item 4: a second assemble drops the old material's keys
"$BIN/assemble" --loading confined --confinement 1 a.dem >a2.dem
for k in material_radius_factor units_stiffness_gpa units_length_mm units_layer_thickness_mm; do
    check "assemble again without --material: $k dropped" test -z "$(hdr $k a2.dem)"
done
expect_fail 1 "no units_* header keys for --physical" "$BIN/dem-cat" --section grains --physical a2.dem
"$BIN/assemble" --units u.txt a.dem >a3.dem
check "assemble again with --units only: the new units, the old c_r gone" \
    test "$(hdr units_layer_thickness_mm a3.dem)" = 2 -a -z "$(hdr material_radius_factor a3.dem)"
