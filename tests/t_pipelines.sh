# SPDX-License-Identifier: GPL-2.0-or-later
# The experiment pipelines end to end on a small specimen (200 grains, one
# seed): every case of `make paper` produces its tables and figures, the
# report is generated from the tables (change a table, the report follows),
# a second `make` does nothing, and a rebuilt tool reruns exactly the steps
# that use it.
. "$TESTS/lib.sh"
R=$PWD/res
# (the laboratory's test, updated geometry, to 0.8 % strain: its pipeline, not its band)
M=(make -s --no-print-directory -C "$ROOT" BIN="$BIN" BUILD="$BUILD" RESULTS="$R" SEEDS=1 PACK_OPTS="--grains 200" LAB_STRAIN=0.008)
"${M[@]}" paper > make.out 2> make.err
check "make paper (200 grains, 1 seed) succeeds" test $? -eq 0
for c in biaxial uniaxial-parallel uniaxial-perpendicular stiffness-sweep/k1.0 stiffness-sweep/k0.8 \
         stiffness-sweep/k0.6 cementation/strong cementation/medium cementation/weak biaxial-lab; do
    f=$R/$c/seed-1/curve.tsv
    check "$c: curve.tsv has the required columns" \
        awk -F'\t' 'NR==1{n=split("event load_factor load_rel axial_strain lateral_strain volumetric_strain kyy_rel kxx_rel mode cracks",w," "); for(i=1;i<=n;i++){ok=0; for(j=1;j<=NF;j++) if($j==w[i]) ok=1; if(!ok) exit 1}} END{exit NR<3}' "$f"
    check "$c: ensemble table written" test -s "$R/$c/ensemble.tsv"
    check "$c: peak row has load_rel 1" awk -F'\t' 'NR==1{for(j=1;j<=NF;j++) if($j=="load_rel") c=j} NR>1 && $c==1 {f=1} END{exit !f}' "$f"
done
for fig in biaxial/fig07 biaxial/fig08 biaxial/fig09 biaxial/fig10 biaxial/fig11 biaxial/fig12 \
           biaxial/fig09-ensemble uniaxial/fig15 uniaxial/fig16 stiffness-sweep/fig13 cementation/fig14; do
    check "figure $fig.png is a PNG" sh -c "head -c 8 '$R/$fig.png' | grep -q PNG"
    check "figure $fig.pdf is a PDF" sh -c "head -c 5 '$R/$fig.pdf' | grep -q '%PDF-'"
done
check "REPORT.md names every claim F1-F10" sh -c "for f in F1 F2 F3 F4 F5 F6 F7 F8 F9 F10; do grep -q \"\$f \" '$R/REPORT.md' || exit 1; done"
check "REPORT.md: every case of make paper ran (F1-F10 have numbers)" sh -c "! grep -qE '^\| (F1-F6, F9|F7|F8|F10) \|.*not run \(n/a\)' '$R/REPORT.md'"
check "REPORT.md: the stress paths and the size effect, not run by make paper, say 'not run (n/a)'" sh -c \
    "grep -q '^| F11 | k decreases with pressure | not run (n/a) |' '$R/REPORT.md' && grep -q '^not run (n/a): \`make size-effect\`' '$R/REPORT.md'"
check "REPORT.md: the laboratory column of this run carries no date" sh -c "grep -q '| laboratory test (frictional' '$R/REPORT.md' && ! grep -q 'an earlier run' '$R/REPORT.md'"
check "REPORT.md: the laboratory's test is a column beside the paper's rules" \
    grep -q "laboratory test (frictional, confined, membrane" "$R/REPORT.md"
check "the laboratory's test: assembled with the membrane and platen friction, run on the updated geometry" \
    sh -c "grep -q '^loading_sides membrane' '$R/biaxial-lab/seed-1/assembled.dem' 2>/dev/null || \
           $BIN/dem-cat '$R/biaxial-lab/seed-1/assembled.dem' 2>/dev/null | grep -q '^loading_sides membrane'"
# nothing to do the second time
"${M[@]}" -n paper > again.txt 2>&1
check "a second make paper runs no tool" sh -c "! grep -qE '/(pack|cement|assemble|load-step|flow|crack-stats) |report.py|figures.sh' again.txt"

# the figures are make targets (issue 18, item 5): a figure removed, or
# left behind by an interrupted run, is remade; a changed script redraws
rm "$R/biaxial/fig10.png"
"${M[@]}" -n biaxial > refig.txt 2>&1
check "a removed biaxial/fig10.png: make biaxial reruns figures.sh all" grep -q "figures.sh all .*biaxial/seed-1 .*biaxial" refig.txt
check "a removed biaxial/fig10.png: no tool reruns" sh -c "! grep -qE '/(pack|cement|assemble|load-step|flow|crack-stats) ' refig.txt"
"${M[@]}" biaxial > /dev/null 2>&1
check "make biaxial remakes fig10.png" sh -c "head -c 8 '$R/biaxial/fig10.png' | grep -q PNG"
"${M[@]}" -n -W pipelines/figures/fig15.gp uniaxial > refig15.txt 2>&1   # as if fig15.gp had changed
check "a changed pipelines/figures/fig15.gp: make uniaxial redraws fig15 (and not fig16)" sh -c "grep -q 'figures.sh fig15 ' refig15.txt && ! grep -q 'figures.sh fig16 ' refig15.txt"

# Ctrl-C during the figure stage of make biaxial (SIGINT to make's process
# group): every figure left is complete, and the next make redraws
set -m
"${M[@]}" -W pipelines/figures/fig07.gp biaxial > /dev/null 2>&1 &
pid=$!
for i in $(seq 400); do ls "$R"/biaxial/.fig0*tmp* > /dev/null 2>&1 && break; sleep 0.025; done
kill -INT -- -"$pid" 2> /dev/null; wait "$pid" 2> /dev/null; rc=$?
set +m
sleep 0.3
whole() { "$PYTHON" "$TESTS/png_pixel.py" --whole "$R"/biaxial/*.png || return 1
          for f in "$R"/biaxial/*.pdf; do tail -c 8 "$f" | grep -q '%%EOF' || return 1; done; }
stopped_clean() { test "$rc" -ne 0 && ! ls "$R"/biaxial/.*tmp* > /dev/null 2>&1 && ! pgrep -f "gnuplot .*$R/biaxial/" > /dev/null; }
check "Ctrl-C in make biaxial's figures: make stops (exit $rc), no temporaries, no gnuplot left" stopped_clean
check "Ctrl-C in make biaxial's figures: every figure left is complete" whole
"${M[@]}" biaxial > /dev/null 2>&1
check "the next make biaxial redraws: all eight biaxial figures complete" sh -c "test \$(ls '$R'/biaxial/*.png | wc -l) = 8"
check "the next make biaxial: every figure complete" whole

# make help lists every experiment target (issue 18, item 16)
make -s --no-print-directory -C "$ROOT" help > help.txt 2> help.err
check "make help: exit 0, no messages" test $? -eq 0 -a ! -s help.err
check "make help lists every experiment target and paraview" sh -c \
    "for t in biaxial uniaxial uniaxial-parallel uniaxial-perpendicular stiffness-sweep cementation biaxial-contact biaxial-lab paper paraview help; do grep -qE \"^  make \$t( |\$)\" help.txt || { echo missing \$t; exit 1; }; done"

# the report is computed from the tables: double the biaxial peak onset
cp "$R/REPORT.md" report.before
f=$R/biaxial/seed-1/crack-stats.stats
awk -F'\t' -v OFS='\t' '$1=="onset_first_crack"{$2=0.123456} {print}' "$f" > x && cat x > "$f"
"$PYTHON" "$ROOT/pipelines/report.py" "$R" 2> /dev/null
check "REPORT.md is regenerated from the tables (edited onset appears)" grep -q "12 %" "$R/REPORT.md"
check "REPORT.md changed with the table" sh -c "! cmp -s report.before '$R/REPORT.md'"
# rebuilding flow reruns the flow and later steps of every scene, not pack or load-step
touch "$BIN/flow"
"${M[@]}" -n biaxial > plan.txt 2>&1
check "touching bin/flow reruns flow" grep -q "/flow .*biaxial/seed-1/loaded.dem" plan.txt
check "touching bin/flow does not rerun load-step" sh -c "! grep -q '/load-step ' plan.txt"
check "touching bin/flow does not rerun pack" sh -c "! grep -q '/pack ' plan.txt"

# the stress paths under the frictional model (issue 17 item 4): make hydrostatic and
# ratio-sweep also run their proportional scenes with assemble --model frictional, and
# the stress-path report gives F11 and F12 a per-seed verdict row of that model
"${M[@]}" hydrostatic ratio-sweep > sp.out 2> sp.err
check "make hydrostatic ratio-sweep (200 grains, 1 seed) succeeds" test $? -eq 0
SPR=$R/stress-paths/REPORT.md
check "stress-paths REPORT.md: F12 has a frictional-model row with a per-seed verdict" \
    grep -qE "^\| F12, frictional model \|.*\| \**holds in [01] of 1 \(s1 (yes|no)\)\** \|" "$SPR"
# F11's tolerance is the seed sd: from one seed there is none (issue 28 item 13)
for c in "F11 near-hydrostatic" "F11, frictional model"; do
    check "stress-paths REPORT.md: $c with one seed: verdict n/a, tolerance n/a" \
        grep -qE "^\| $c.*\(n/a: fewer than 2 seeds\) \| n/a \|" "$SPR"
done
# what the F11 number is (issue 28 item 6): the end of the envelope, crushing or the peak
check "stress-paths REPORT.md: F11 rows say whether their end is a crushing or the peak" \
    test "$(grep -cE '^\| F11.*\| k_yy/k0 at (crushing|the peak \(no grain crushed\)|crushing or the peak \(crushing in [0-9]+ of [0-9]+ seeds\)) \(mean stress' "$SPR")" = 2
# the frictional model is refused by load-step, not assemble (issue 28 item 14)
check "stress-paths REPORT.md: load-step (not assemble) refuses the frictional model under non-proportional loading" \
    sh -c "grep -q 'load-step refuses it under non-proportional loading' '$SPR' && ! grep -q 'assemble refuses' '$SPR'" 
check "stress-paths REPORT.md: the paper-rule rows of F11 and F12 stay" sh -c \
    "grep -q '^| F11 near-hydrostatic loading' '$SPR' && grep -q '^| F12 at increasing deviatoric' '$SPR'"
check "stress-paths REPORT.md says the confined and lab-path scenes have no frictional variant" \
    grep -q "so the confined and lab-path scenes have no frictional variant" "$SPR"
"${M[@]}" -n RESULTS="$PWD/res-plan" hydrostatic ratio-sweep > plan-sp.txt 2>&1
check "the frictional scenes are assembled with --model frictional, the paper's without" sh -c \
    "grep -q -- '--model frictional .*frictional/hydrostatic/medium/seed-1/assembled.dem' plan-sp.txt && \
     grep -q -- '--model frictional .*frictional/ratio-sweep/r8/seed-1/assembled.dem' plan-sp.txt && \
     grep -q -- 'assemble .*stress-paths/ratio-sweep/r8/seed-1/assembled.dem' plan-sp.txt && \
     ! grep -E -- '--model frictional .*stress-paths/(hydrostatic|ratio-sweep)/' plan-sp.txt"
"${M[@]}" -n SP_FRICTIONAL=no RESULTS="$PWD/res-nofric" hydrostatic ratio-sweep confined lab-path > nofric.txt 2>&1
check "the frictional F11 scene runs on past the first fall (the stop rule of biaxial-frictional)" \
    grep -q -- 'load-step .*--until-post-peak 0.5 --post-peak-window 25 --until-strain 0.05 .*frictional/hydrostatic/medium/seed-1/assembled.dem' plan-sp.txt
# a bad stress-path knob is refused before any folder is made (issue 28 item 8), and a
# stale scene folder of an earlier failure (sabc/, no tables) does not break make confined
"${M[@]}" RESULTS="$PWD/res-abc" confined CONFINEMENTS=abc > abc.out 2> abc.err
check "make confined CONFINEMENTS=abc: exit 2, says why, makes no folder" \
    sh -c "test $? -eq 2 && grep -q \"CONFINEMENTS='abc' is not a list of numbers\" abc.err && test ! -e res-abc"
mkdir -p "$R/stress-paths/confined/sabc/seed-1"
"${M[@]}" confined CONFINEMENTS="0 1" > conf.out 2> conf.err
check "make confined with a stale sabc/ scene folder succeeds" test $? -eq 0
# LAB_S1 outside CONFINEMENTS: its confined run is made for the lab path (issue 28 item 16)
"${M[@]}" -n RESULTS="$PWD/res-lab" lab-path LAB_S1=20 LAB_S2=30 > lab20.txt 2> lab20.err
check "make lab-path LAB_S1=20: planned, with the confined run at 20" \
    sh -c "test $? -eq 0 && grep -q -- '--confinement 20 .*confined/s20/seed-1/assembled.dem' lab20.txt"
check "SP_FRICTIONAL=no (and confined, lab-path): no frictional scene planned" sh -c "! grep -q -- '--model frictional' nofric.txt"
# without the frictional scenes the report has no frictional row (the paper's report unchanged)
mkdir -p nofric && cp -r "$R/stress-paths/hydrostatic" "$R/stress-paths/ratio-sweep" nofric/
"$PYTHON" "$ROOT/pipelines/report.py" --paths nofric ratio-sweep 1 0 1,2,4,8 2> /dev/null
check "no frictional scenes: no frictional row, no sentence" sh -c "! grep -q frictional nofric/REPORT.md && grep -q '^| F12 at increasing' nofric/REPORT.md"

# make paraview exports the stress-path scenes too (issue 28 item 17): a
# confined scene and the lab path, their series read by paraview.py's layout
for c in stress-paths/confined/s1 stress-paths/lab-path; do
    "${M[@]}" paraview CASE=$c > pv.out 2> pv.err
    check "make paraview CASE=$c: exit 0, a .pvd series with frames" \
        sh -c "test $? -eq 0 && test -s '$R/$c/seed-1/paraview/specimen_grains.pvd' && test \$(ls '$R/$c/seed-1/paraview/' | grep -c '^specimen_grains_.*\.vtu$') -gt 1"
done
expect_fail 2 "is not a scene" "${M[@]}" paraview CASE=stress-paths/nosuch
# and the laboratory's test (issue 35 item 10): a scene of make paraview,
# named in make help's scene list
"${M[@]}" -n paraview CASE=biaxial-lab > pvlab.n 2>&1
check "make paraview CASE=biaxial-lab: a scene (its paraview.py step planned)" \
    grep -q "paraview.py --out $R/biaxial-lab/seed-1/paraview.tmp" pvlab.n
check "make help: biaxial-lab in the paraview scene list" \
    sh -c "make -s --no-print-directory -C '$ROOT' help | grep -A1 'scenes:' | grep -qw biaxial-lab"
# SIZES_UNDEFORMED follows SIZES (issue 28 item 17): SIZES=650 packs no 100 000-grain specimen
"${M[@]}" -n RESULTS="$PWD/res-se" size-effect SIZES=650 > se650.txt 2>&1
check "make size-effect SIZES=650: no undeformed 100000 or 200000-grain specimen planned" \
    sh -c "grep -q 'n650/specimens/seed-1/cemented.dem' se650.txt && ! grep -q 'n100000\|n200000' se650.txt"
"${M[@]}" -n RESULTS="$PWD/res-se" size-effect SIZES=650 SIZES_UNDEFORMED=1000 > se1000.txt 2>&1
check "...and with SIZES_UNDEFORMED=1000 given, that one" grep -q 'n1000/specimens/seed-1/top-flow.tsv' se1000.txt
