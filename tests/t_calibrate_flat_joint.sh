# SPDX-License-Identifier: GPL-2.0-or-later
# calibrate under the flat-joint model (docs/MODEL-calibration.md, "Other
# material models"; docs/MODEL-flat-joint.md): the model and its elements
# per interface pass through every specimen of the search and of the check
# run (the search's first evaluation is Table 2 under the flat joint, the
# check run is --predict of the material file written), the material file
# names the model and its joint_elements and round-trips through assemble
# --material and --predict --rock-out, `make calibrate MODEL=flat-joint`
# writes its own folder, and every bad value of the new option and keys
# fails (exit 2 for options, 1 for files) with its message and empty stdout.
. "$TESTS/lib.sh"
C="$BIN/calibrate"
SM="--grains 150 --seeds 2-3" # seed 1 of 150 grains has no load-bearing path
printf 'demrock-material 1\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' > t2.txt
printf 'demrock-material 1\nmodel flat-joint\njoint_elements 2\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' > fj2.txt
TG='target ucs 40 8 MPa lab
target tensile 6 3 MPa lab'
printf 'demrock-rock 1\nname fjrock\nmodel flat-joint\njoint_elements 2\n%s\n' "$TG" > fj.rock
printf 'demrock-rock 1\nname plain\n%s\n' "$TG" > plain.rock

# ---- a tiny calibration: the rock file's model flat-joint, joint_elements 2 ----
"$C" $SM --max-evals 3 --out o --material found.txt fj.rock > cal.tsv
check "calibrate fj.rock (model flat-joint, joint_elements 2): exit 0" test $? -eq 0
check "summary: model flat-joint, joint_elements 2, the elements held" \
    sh -c "grep -qx 'model	flat-joint' cal.tsv && grep -qx 'joint_elements	2' cal.tsv &&
           grep -q '^unidentifiable	.*joint_elements (held at 2)' cal.tsv"
check "the material file names the model and its elements (model flat-joint, joint_elements 2)" \
    sh -c "grep -qx 'model flat-joint' found.txt && grep -qx 'joint_elements 2' found.txt"
# the search ran the flat joint: its first evaluation is Table 2's shape
# (G/E 2, Cs/Ct 2, Cg/Ct 8), whose UCS / T the strength scale leaves as is
"$C" --predict fj2.txt $SM > p_fj.tsv
"$C" --predict t2.txt $SM > p_paper.tsv
r_search=$(awk -F'\t' 'NR==2{printf "%.17g", $5 / $8}' o/search.tsv)
r_fj=$(awk -F'\t' '$1=="ucs_MPa"{u=$2} $1=="tensile_MPa"{t=$2} END{printf "%.17g", u / t}' p_fj.tsv)
r_paper=$(awk -F'\t' '$1=="ucs_MPa"{u=$2} $1=="tensile_MPa"{t=$2} END{printf "%.17g", u / t}' p_paper.tsv)
check "search evaluation 1: UCS / T $r_search is the flat joint's at Table 2 ($r_fj; rel 1e-12)" \
    close_rel "$r_search" "$r_fj" 1e-12
far() { ! close_rel "$@"; }
check "... and not the paper model's ($r_paper; the check can fail)" far "$r_search" "$r_paper" 1e-6
# the check run is the material file's: --predict of it gives the achieved numbers bit for bit
"$C" --predict found.txt $SM --rock-out back.rock > back.tsv
for k in ucs_MPa tensile_MPa e50_GPa; do
    check "--predict found.txt: $k is the calibration's check run, bit for bit" \
        test "$(stat_of $k back.tsv)" = "$(stat_of $k cal.tsv)" -a -n "$(stat_of $k cal.tsv)"
done
grep -v '^model \|^joint_elements ' found.txt > found-paper.txt
"$C" --predict found-paper.txt $SM > back-paper.tsv
check "... and the same numbers without the model lines differ (the paper model's; can fail)" \
    test "$(stat_of ucs_MPa back-paper.tsv)" != "$(stat_of ucs_MPa cal.tsv)"
check "--rock-out of a flat-joint material: model flat-joint and joint_elements 2 lines" \
    sh -c "grep -qx 'model flat-joint' back.rock && grep -qx 'joint_elements 2' back.rock"
"$C" back.rock $SM --max-evals 1 > back-cal.tsv
check "the rock file written reads back: calibrate back.rock runs the flat joint with 2 elements" \
    sh -c "test \$? -eq 0 && grep -qx 'model	flat-joint' back-cal.tsv && grep -qx 'joint_elements	2' back-cal.tsv"
# the material file through assemble --material: the stream's model keys
"$BIN/pack" --grains 150 --seed 1 | "$BIN/cement" > sp.dem
"$BIN/assemble" --material found.txt sp.dem > as.dem
check "assemble --material found.txt: material_model flat-joint, material_joint_elements 2" \
    test "$(header_value material_model as.dem) $(header_value material_joint_elements as.dem)" = "flat-joint 2"
# --model flat-joint on a rock file without a model line: assemble's default elements
"$C" --model flat-joint $SM --max-evals 1 --material m4.txt plain.rock > cal4.tsv
check "--model flat-joint plain.rock: exit 0, joint_elements 4 (the default) in the summary and the file" \
    sh -c "test \$? -eq 0 && grep -qx 'joint_elements	4' cal4.tsv && grep -qx 'model flat-joint' m4.txt && grep -qx 'joint_elements 4' m4.txt"
"$C" --model flat-joint --joint-elements 8 $SM --max-evals 1 --material m8.txt plain.rock > cal8.tsv
check "--joint-elements 8: joint_elements 8 in the summary and the file" \
    sh -c "grep -qx 'joint_elements	8' cal8.tsv && grep -qx 'joint_elements 8' m8.txt"
# --friction: the broken elements' mu, held, through the specimens and the files
"$C" --model flat-joint --friction 0.8 $SM --max-evals 1 --material mf.txt plain.rock > calf.tsv
check "--friction 0.8: the summary's friction, the held list and the material file's line" \
    sh -c "grep -qx 'friction	0.8' calf.tsv && grep -q 'element friction (held at 0.8)' calf.tsv && grep -qx 'friction 0.8' mf.txt"
check "... and the specimens: another UCS than with the default friction (can fail)" \
    test "$(stat_of ucs_MPa calf.tsv)" != "$(stat_of ucs_MPa cal4.tsv)"
"$C" --predict mf.txt $SM --rock-out mf.rock > pf.tsv
check "--predict mf.txt: the calibration's UCS bit for bit, and --rock-out's friction 0.8 line" \
    sh -c "test '$(stat_of ucs_MPa pf.tsv)' = '$(stat_of ucs_MPa calf.tsv)' && grep -qx 'friction 0.8' mf.rock"
"$BIN/assemble" --material mf.txt sp.dem > asf.dem
check "assemble --material mf.txt: material_friction 0.8" test "$(header_value material_friction asf.dem)" = 0.8
expect_fail 2 "--material mf.txt sets friction: not with --friction" "$BIN/assemble" --material mf.txt --friction 0.3 sp.dem
"$C" $SM --max-evals 1 --material mp.txt plain.rock > calp.tsv
check "without --model: the paper's model, no joint_elements or friction key or line" \
    sh -c "grep -qx 'model	paper' calp.tsv && ! grep -q 'joint_elements\|^friction' calp.tsv mp.txt"

# ---- bad options: exit 2, the message, empty stdout ----
expect_fail 2 "joint-elements" "$C" --model flat-joint --joint-elements 1 plain.rock
expect_fail 2 "joint-elements" "$C" --model flat-joint --joint-elements 65 plain.rock
expect_fail 2 "joint-elements" "$C" --model flat-joint --joint-elements two plain.rock
expect_fail 2 "model" "$C" --model plastic plain.rock
expect_fail 2 "--joint-elements needs the model flat-joint (--model flat-joint, or the rock file's model line)" \
    "$C" --joint-elements 4 plain.rock
expect_fail 2 "--model paper: the rock file fj.rock:3 names model flat-joint" "$C" --model paper fj.rock
expect_fail 2 "--joint-elements 4: the rock file fj.rock:4 sets joint_elements 2" "$C" --joint-elements 4 fj.rock
expect_fail 2 "--joint-elements needs the model flat-joint (--model flat-joint, or the material file's model line)" \
    "$C" --predict t2.txt --joint-elements 4 --seeds 1
expect_fail 2 "--joint-elements 4: the material file fj2.txt:3 sets joint_elements 2" \
    "$C" --predict fj2.txt --joint-elements 4 --seeds 1
expect_fail 2 "--confined-path constant: the flat-joint model runs under proportional loading only" \
    "$C" --predict t2.txt --model flat-joint --confined --confined-path constant --seeds 1
expect_fail 2 "friction" "$C" --model flat-joint --friction -0.1 plain.rock
expect_fail 2 "friction" "$C" --model flat-joint --friction 11 plain.rock
expect_fail 2 "--friction needs the model frictional or flat-joint (--model, or the rock file's model line)" \
    "$C" --friction 0.5 plain.rock
printf 'demrock-rock 1\nmodel flat-joint\nfriction 0.7\n%s\n' "$TG" > fjf.rock
expect_fail 2 "--friction 0.5: the rock file fjf.rock:3 sets friction 0.7" "$C" --friction 0.5 fjf.rock
expect_fail 2 "--friction needs the model frictional or flat-joint (--model, or the material file's model line)" \
    "$C" --predict t2.txt --friction 0.5 --seeds 1
expect_fail 2 "--friction 0.5: the material file mf.txt:5 sets friction 0.8" "$C" --predict mf.txt --friction 0.5 --seeds 1
expect_fail 2 "--confined-path constant: the material file fj2.txt:2 is for the flat-joint model, which runs under proportional loading only" \
    "$C" --predict fj2.txt --confined --confined-path constant --seeds 1
expect_fail 2 "--confined-path needs --predict" "$C" --confined-path proportional plain.rock

# ---- bad rock-file keys: exit 1, file:line, empty stdout ----
T='target ucs 20 2 MPa lab'
bad() { # bad NAME MESSAGE LINES...
    local n=$1 m=$2; shift 2; printf '%s\n' "$@" > $n.rock
    expect_fail 1 "$n.rock:$m" "$C" --grains 100 --seeds 1 $n.rock
}
bad je1 "3: joint_elements must be an integer in [2, 64], not '1'" 'demrock-rock 1' 'model flat-joint' 'joint_elements 1' "$T"
bad je65 "3: joint_elements must be an integer in [2, 64], not '65'" 'demrock-rock 1' 'model flat-joint' 'joint_elements 65' "$T"
bad jefrac "3: joint_elements must be an integer in [2, 64], not '2.5'" 'demrock-rock 1' 'model flat-joint' 'joint_elements 2.5' "$T"
bad jeword "3: joint_elements must be an integer in [2, 64], not 'four'" 'demrock-rock 1' 'model flat-joint' 'joint_elements four' "$T"
bad jetwo "3: joint_elements must be an integer in [2, 64], not '4 5'" 'demrock-rock 1' 'model flat-joint' 'joint_elements 4 5' "$T"
bad jenone "3: joint_elements must be an integer in [2, 64], not ''" 'demrock-rock 1' 'model flat-joint' 'joint_elements' "$T"
bad jetwice "4: key joint_elements given twice (first at line 3)" 'demrock-rock 1' 'model flat-joint' 'joint_elements 4' 'joint_elements 4' "$T"
bad jepaper "2: joint_elements needs the line model flat-joint" 'demrock-rock 1' 'joint_elements 4' "$T"
bad jefric "2: joint_elements needs the line model flat-joint" 'demrock-rock 1' 'joint_elements 4' 'model frictional' "$T"
bad fjpath "3: confined_path constant: the flat-joint model runs under proportional loading only" \
    'demrock-rock 1' 'model flat-joint' 'confined_path constant' "$T"
bad frneg "3: friction must be a number in [0, 10], not '-1'" 'demrock-rock 1' 'model flat-joint' 'friction -1' "$T"
bad frbig "3: friction must be a number in [0, 10], not '12'" 'demrock-rock 1' 'model frictional' 'friction 12' "$T"
bad frword "3: friction must be a number in [0, 10], not 'high'" 'demrock-rock 1' 'model flat-joint' 'friction high' "$T"
bad frtwo "3: friction must be a number in [0, 10], not '0.5 0.6'" 'demrock-rock 1' 'model flat-joint' 'friction 0.5 0.6' "$T"
bad frtwice "4: key friction given twice (first at line 3)" 'demrock-rock 1' 'model flat-joint' 'friction 0.5' 'friction 0.5' "$T"
bad frpaper "2: friction needs the line model frictional or flat-joint" 'demrock-rock 1' 'friction 0.5' "$T"
# material files: friction's range and its model (exit 1, file:line)
badmat() { local n=$1 m=$2; shift 2; printf '%s\n' "$@" > $n.txt
    expect_fail 1 "$n.txt:$m" "$BIN/assemble" --material $n.txt sp.dem; }
badmat mfneg "2: friction must be in [0, 10], not '-2'" 'demrock-material 1' 'friction -2' 'model flat-joint'
badmat mftwice "3: key friction given twice" 'demrock-material 1' 'friction 1' 'friction 1'
badmat mfpaper "2: friction needs the line model frictional or flat-joint" 'demrock-material 1' 'friction 0.5' 'E 1' 'G 1' 'Ct 1' 'Cs 1' 'Cg 1'
bad fjmodel "2: model: 'flat_joint' is not paper, frictional or flat-joint" 'demrock-rock 1' 'model flat_joint' "$T"

# ---- make calibrate ROCK=berea MODEL=flat-joint (2 seeds of 150 grains, 3 evaluations) ----
R=$PWD/res
M=(make -s --no-print-directory -C "$ROOT" BIN="$BIN" BUILD="$BUILD" RESULTS="$R" CAL_SEEDS=2-3 CAL_GRAINS=150)
cp "$ROOT/fixtures/rocks/berea.rock" berea.rock
"${M[@]}" calibrate ROCK=berea MODEL=flat-joint CAL_OPTS='--max-evals 3' > mk.out 2> mk.err
D=$R/calibrate/berea-flat-joint
check "make calibrate ROCK=berea MODEL=flat-joint: exit 0, the report in calibrate/berea-flat-joint/" \
    sh -c "test \$? -eq 0 && grep -qx 'calibrate: the report is $D/REPORT.md' mk.out"
check "... its material file names model flat-joint and joint_elements 4, the summary and REPORT.md the model" \
    sh -c "grep -qx 'model flat-joint' '$D/material.txt' && grep -qx 'joint_elements 4' '$D/material.txt' &&
           grep -qx 'model	flat-joint' '$D/summary.tsv' && grep -q 'model flat-joint' '$D/REPORT.md'"
check "... achieved.tsv has UCS, tensile strength and friction angle rows with a z" \
    awk -F'\t' '($1=="ucs" || $1=="tensile" || $1=="friction_angle") && $8!="nan" {n++} END{exit n!=3}' "$D/achieved.tsv"
check "... the figure's title names the model" grep -q 'berea, model flat-joint, seeds 2-3' "$D/calibration.gp"
check "... and no berea/ folder of the paper's model is made" test ! -e "$R/calibrate/berea"
# --max-evals is checked between Nelder-Mead iterations (one iteration
# evaluates up to 2 shapes in 1-D), plus the check's: 6 at most, 18 without
check "... CAL_OPTS reached calibrate: at most 6 evaluations (--max-evals 3)" \
    test "$(stat_of evaluations "$D/summary.tsv")" -le 6
