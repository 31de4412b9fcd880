# SPDX-License-Identifier: GPL-2.0-or-later
# Rock files (issue 26; docs/MODEL-calibration.md): every line type added for
# the sourced rocks has a file:line error for a bad value (one case each:
# exit 1, the message, empty stdout), a target without a source is refused,
# a prediction outside the rock's range is flagged in achieved.tsv and on
# stderr, a property no target constrains is "not identified" (no number; the
# modulus is shown, flagged: issue 35 item 8), a seed without a load-bearing
# path is left out of the ensemble, a calibrated material records its model,
# and the shipped rock files read.
. "$TESTS/lib.sh"
C="$BIN/calibrate"
bad() { # bad NAME MESSAGE LINES...
    local n=$1 m=$2; shift 2; printf '%s\n' "$@" > $n.rock
    expect_fail 1 "$n.rock:$m" "$C" --grains 100 --seeds 1 $n.rock
}
T='target ucs 20 2 MPa lab'
# ---- range NAME LO HI UNIT SOURCE ----
bad rname "2: range of an unknown property 'strength'" 'demrock-rock 1' 'range strength 1 2 MPa x' "$T"
bad rnum "2: range ucs: LO 'one' and HI '250' must be numbers" 'demrock-rock 1' 'range ucs one 250 MPa x' "$T"
bad rhi "2: range ucs: LO 'MPa' and HI '' must be numbers" 'demrock-rock 1' 'range ucs MPa' "$T"
bad rorder "2: range ucs: LO 250 is not below HI 1" 'demrock-rock 1' 'range ucs 250 1 MPa x' "$T"
bad runit "2: range e50: unit 'MPa', expected GPa" 'demrock-rock 1' 'range e50 0.1 30 MPa x' "$T"
bad rsource "2: range ucs: no source (cite where the range comes from)" 'demrock-rock 1' 'range ucs 1 250 MPa' "$T"
bad rtwice "3: range ucs given twice (first at line 2)" 'demrock-rock 1' 'range ucs 1 250 MPa x' 'range ucs 1 200 MPa y' "$T"
# ---- model paper|frictional, confined_path constant|proportional ----
bad model "2: model: 'plastic' is not paper or frictional" 'demrock-rock 1' 'model plastic' "$T"
bad model2 "2: model: 'paper frictional' is not paper or frictional" 'demrock-rock 1' 'model paper frictional' "$T"
bad modeltwice "3: key model given twice" 'demrock-rock 1' 'model paper' 'model frictional' "$T"
bad path "2: confined_path: 'held' is not constant or proportional" 'demrock-rock 1' 'confined_path held' "$T"
bad pathfric "3: confined_path constant: the frictional model runs under proportional loading only" \
    'demrock-rock 1' 'model frictional' 'confined_path constant' "$T"
# ---- target k_ratio_hydrostatic@P VALUE UNCERTAINTY 1 SOURCE ----
bad krp "2: target k_ratio_hydrostatic needs its pressure: k_ratio_hydrostatic@P" 'demrock-rock 1' 'target k_ratio_hydrostatic 0.65 0.1 1 lab'
bad krp0 "2: target k_ratio_hydrostatic needs its pressure" 'demrock-rock 1' 'target k_ratio_hydrostatic@0 0.65 0.1 1 lab'
bad krunit "2: target k_ratio_hydrostatic: unit 'mD', expected 1" 'demrock-rock 1' 'target k_ratio_hydrostatic@20 0.65 0.1 mD lab'
bad krval "2: target k_ratio_hydrostatic: impossible value -0.5" 'demrock-rock 1' 'target k_ratio_hydrostatic@20 -0.5 0.1 1 lab'
bad krtwice "3: target k_ratio_hydrostatic@20 given twice (first at line 2)" 'demrock-rock 1' \
    'target k_ratio_hydrostatic@20 0.65 0.1 1 a' 'target k_ratio_hydrostatic@20 0.6 0.1 1 b'
lines=('demrock-rock 1'); for p in 1 2 3 4 5 6 7 8 9; do lines+=("target k_ratio_hydrostatic@$p 0.9 0.1 1 lab"); done
bad krmany "10: more than 8 k_ratio_hydrostatic lines" "${lines[@]}"
# a target without a source is refused, whatever its kind
bad nosrc_kr "2: target k_ratio_hydrostatic: no source" 'demrock-rock 1' 'target k_ratio_hydrostatic@20 0.65 0.1 1'
bad nosrc_phi "2: target friction_angle: no source" 'demrock-rock 1' 'target friction_angle 50 6 deg   '
bad nosrc_ucs "2: target ucs: no source" 'demrock-rock 1' 'target ucs 78 16 MPa'

# ---- the shipped rock files read (a bad line would fail here; 1 seed of 100 grains is enough) ----
for r in berea castlegate bentheimer excavation kernriver saltwash; do
    "$C" --grains 100 --seeds 1 --max-evals 1 "$FIXTURES/rocks/$r.rock" > $r.tsv 2> $r.err
    check "fixtures/rocks/$r.rock: read and run (exit 0)" test $? -eq 0
done
check "berea.rock: ucs, tensile and friction_angle targets" \
    test "$(awk '$1=="target"{print $2}' "$FIXTURES/rocks/berea.rock" | tr '\n' ' ')" = "ucs tensile friction_angle "
check "castlegate.rock: k0 and k_ratio_hydrostatic@20.68 (-35 %) targets" \
    test "$(awk '$1=="target"{print $2 ":" $3}' "$FIXTURES/rocks/castlegate.rock" | tr '\n' ' ')" = "k0:900 k_ratio_hydrostatic@20.68:0.65 "

# ---- the sources travel with the repository (issue 35 item 9) ----
# fixtures/rocks/SOURCES.md holds them; no rock file, doc, README line or
# pipeline cites a file outside the repository; every target that cites
# SOURCES.md names a rock it has a section or row of, and every number of
# the citation (before its reference in parentheses) is in SOURCES.md
S=$FIXTURES/rocks/SOURCES.md
check "fixtures/rocks/SOURCES.md: the sources, with the Castlegate, Berea and other sandstones' tables" \
    sh -c "grep -q '^### Castlegate sandstone' '$S' && grep -q '^### Berea sandstone' '$S' && grep -q '^### Other sandstones' '$S' && test \$(grep -c '^|' '$S') -ge 20"
check "no rock file, doc, README or pipeline cites ../shared or ROCK-DATA.md" \
    sh -c "! grep -l '\.\./shared\|ROCK-DATA' '$ROOT'/fixtures/rocks/*.rock '$ROOT'/docs/*.md '$ROOT'/README.md '$ROOT'/pipelines/*.sh '$ROOT'/pipelines/*.py"
"$PYTHON" - "$S" "$FIXTURES"/rocks/*.rock <<'PY'
import re, sys
src = open(sys.argv[1]).read()
n, bad = 0, []
for path in sys.argv[2:]:
    for line in open(path):
        w = line.split()
        if not w or w[0] != "target" or "SOURCES.md" not in line:
            continue
        n += 1
        cit = line.split("SOURCES.md", 1)[1]
        rock = cit.split()[0].rstrip(",")
        # a heading or the first cell of a row names the rock
        if not re.search(r"^(###[^\n]*|\|[^|\n]*)\b%s\b" % re.escape(rock), src, re.I | re.M):
            bad.append("%s: %s: no section or row of '%s'" % (path, w[1], rock))
        for num in re.findall(r"\d+(?:\.\d+)?", cit.split("(")[0]):
            if not re.search(r"(?<![\d.])%s(?![\d])" % re.escape(num), src):
                bad.append("%s: %s: %s not in SOURCES.md" % (path, w[1], num))
print(("ok - " if n >= 9 and not bad else "not ok - ") +
      "%d targets citing SOURCES.md: their rock and numbers are in it%s" % (n, "; " + "; ".join(bad) if bad else ""))
PY

# ---- out of range: flagged in achieved.tsv and on stderr, with the range's line ----
printf 'demrock-rock 1\n%s\ntarget tensile 2 0.5 MPa lab\nrange tensile 0.1 0.5 MPa a test range\n' "$T" > rg.rock
mkdir -p rg
"$C" --grains 100 --seeds 1-2 --max-evals 3 --out rg rg.rock > rg.tsv 2> rg.err
check "range: exit 0 (a flag, not a failure)" test $? -eq 0
check "range: stderr names the rock file's range line: 'rg.rock:4: achieved tensile ... outside the range 0.1-0.5 MPa (a test range)'" \
    grep -q "^calibrate: rg.rock:4: achieved tensile .* MPa is outside the range 0.1-0.5 MPa (a test range)$" rg.err
check "range: achieved.tsv flags the tensile row OUT OF RANGE, the ucs row (default 1-250 MPa) in range" \
    awk -F'\t' '$1=="tensile"{t=$13} $1=="ucs"{u=$13; lo=$10; hi=$11} END{exit !(t=="OUT OF RANGE" && u=="in range" && lo==1 && hi==250)}' rg/achieved.tsv
# not identified: no poisson target, so no number for it, with the parameter that fixes it
check "not identified: achieved.tsv poisson row has no number and names G/E and a poisson target" \
    awk -F'\t' '$1=="poisson"{f=1; if ($6!="nan" || $13 !~ /^not identified: G\/E held .*a poisson target fixes it/) bad=1} END{exit bad || !f}' rg/achieved.tsv
check "not identified: the summary prints no number for poisson_1" \
    sh -c "grep -q '^poisson_1	not identified: G/E held' rg.tsv && ! grep -q '^poisson_seed_sd' rg.tsv"
# ... except the modulus (issue 35 item 8): without an e50 target E50 is the
# held stiffness scale's, shown and flagged in achieved.tsv, seeds.tsv and the summary
check "no e50 target: achieved.tsv's e50 row has the mean of seeds.tsv's e50_GPa, flagged 'not identified: stiffness_scale ... (the modulus shown is the held scale's)'" \
    awk -F'\t' 'FNR==1{t++; for(i=1;i<=NF;i++) c[t,$i]=i; next}
        t==1 && $1=="e50"{f=1; a=$6; if (!(a>0) || $13 !~ /^not identified: stiffness_scale .*an e50 target fixes it \(the modulus shown is the held scale.s\)$/) bad=1}
        t==2{ s+=$c[2,"e50_GPa"]; n++ }
        END{ m=s/n; d=m-a; if (d<0) d=-d; exit bad || !f || n!=2 || d > 1e-9*m }' rg/achieved.tsv rg/seeds.tsv
check "no e50 target: the summary's e50_GPa is that number, e50_seed_sd one too, and e50_flag says it is not identified" \
    test "$(stat_of e50_GPa rg.tsv)" = "$(awk -F'\t' '$1=="e50"{print $6}' rg/achieved.tsv)" -a \
    "$(awk -F'\t' '$1=="e50_seed_sd" && $2>0 {print "sd"}' rg.tsv)" = sd -a \
    "$(stat_of e50_flag rg.tsv)" = "not identified: stiffness_scale (E, G) held at Table 2: an e50 target fixes it (the modulus shown is the held scale's)"
# the default ranges (Fjaer et al., Table A.1) flag the Table-2 strengths in the default 1 GPa unit
printf 'demrock-material 1\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' > t2.txt
"$C" --predict t2.txt --grains 100 --seeds 1-2 --rock-out t2.rock > /dev/null
sed -i '/^target e50/d; /^target poisson/d; /^target k0/d' t2.rock
"$C" --grains 100 --seeds 1-2 --max-evals 2 --out t2o t2.rock > t2.tsv 2> t2.err
check "default range: ucs of Table 2 at 1 GPa per unit (~10 GPa) flagged 'outside the range 1-250 MPa (sandstones, Fjaer'" \
    grep -q "^calibrate: t2.rock: achieved ucs .* MPa is outside the range 1-250 MPa (sandstones, Fjaer et al. 2008, Table A.1 (default))$" t2.err
check "castlegate: the k reduction at 20.68 MPa says why it cannot be reproduced (no strength or e50 target)" \
    sh -c "$C --grains 100 --seeds 1 --out cg '$FIXTURES/rocks/castlegate.rock' >/dev/null 2>&1 && awk -F'\t' '\$1==\"k_ratio_hydrostatic@20.68\" && \$13 ~ /^not reproducible: .*both are held at Table 2/ {f=1} END{exit !f}' cg/achieved.tsv"

# ---- the frictional model's confined tests on proportional paths ----
"$C" --predict t2.txt --model frictional --confined --grains 200 --seeds 1-2 --out fr --rock-out fr.rock > fr.tsv
check "--predict --model frictional --confined: exit 0, model frictional, proportional path" \
    sh -c "test $? -eq 0 && grep -q '^model	frictional' fr.tsv && grep -q '^confined_path	proportional' fr.tsv && grep -q '^model frictional$' fr.rock"
check "confined.tsv: 3 peaks per seed at sigma1/sigma3 = 20, 10, 6 (rel 1e-12)" \
    awk -F'\t' 'NR>1{ n++; r=$6/$5; d=r-$4; if (d<0) d=-d; if ($3!="ratio" || d > 1e-12*$4) bad=1 } END{exit bad || n!=6}' fr/confined.tsv
# each seed's q is the least-squares slope of its 3 peaks, and its signed angle asin((q-1)/(q+1))
check "confined.tsv: q = least-squares slope of the seed's peaks, friction_deg = asin((q-1)/(q+1)) (rel 1e-9)" \
    awk -F'\t' 'NR>1{ i=$1; x[i]+=$5; y[i]+=$6; xx[i]+=$5*$5; xy[i]+=$5*$6; n[i]++; q[i]=$9; f[i]=$10 }
        END{ for (i in n) { Q=(n[i]*xy[i]-x[i]*y[i])/(n[i]*xx[i]-x[i]^2); d=Q-q[i]; if (d<0) d=-d; if (d > 1e-9*(Q<0?-Q:Q)) bad=1
             if (Q > 0) { s=(Q-1)/(Q+1); p=atan2(s, sqrt(1-s*s))*45/atan2(1,1); d=p-f[i]; if (d<0) d=-d; if (d > 1e-9*(p<0?-p:p)+1e-12) bad=1 } }
             exit bad || length(n)!=2 }' fr/confined.tsv
expect_fail 2 "--confined-path constant: the frictional model runs under proportional loading only" \
    "$C" --predict t2.txt --model frictional --confined --confined-path constant --seeds 1
expect_fail 2 "--model and --confined-path need --predict" "$C" --model frictional "$FIXTURES/rocks/berea.rock"
expect_fail 2 "--confined-path needs --confined" "$C" --predict t2.txt --confined-path proportional --seeds 1
# a friction-angle target the model cannot reach is reported with its z, not hidden
printf 'demrock-rock 1\ntarget ucs 78.4 16 MPa lab\ntarget tensile 6.7 3.4 MPa lab\ntarget friction_angle 50 6 deg lab\n' > phi.rock
"$C" --grains 200 --seeds 1-2 --max-evals 2 --out phi phi.rock > phi.tsv 2>/dev/null
check "friction_angle 50 deg target: exit 0, an achieved row with a number and z, and the envelope of the means" \
    sh -c "test $? -eq 0 && awk -F'\t' '\$1==\"friction_angle\" && \$6!=\"nan\" && \$8!=\"nan\"{f=1} END{exit !f}' phi/achieved.tsv && grep -q '^q_of_mean_peaks	' phi.tsv"

# ---- make calibrate ROCK=berea (2 seeds of 200 grains): REPORT.md and the three figures ----
R=$PWD/res
make -s --no-print-directory -C "$ROOT" BIN="$BIN" BUILD="$BUILD" RESULTS="$R" CAL_SEEDS=1-2 CAL_GRAINS=200 \
    calibrate ROCK=berea > mk.out 2> mk.err
check "make calibrate ROCK=berea: exit 0 and prints where the report is" \
    sh -c "test $? -eq 0 && grep -qx 'calibrate: the report is $R/calibrate/berea/REPORT.md' mk.out"
D=$R/calibrate/berea
check "REPORT.md: a row per target with measured, achieved, z; the parameters; the unidentified ones" \
    sh -c "grep -q '^| ucs | MPa | 78.4 | 16 |' '$D/REPORT.md' && grep -q '^| friction_angle | deg | 50 | 6 |' '$D/REPORT.md' &&
           grep -q '^| e50 | GPa | [0-9.e+]* | [0-9.e+]* | not identified: stiffness_scale.*(the modulus shown is the held scale.s) |$' '$D/REPORT.md' && grep -q '^| poisson | 1 | (no number) | | not identified: G/E' '$D/REPORT.md' &&
           grep -q '^Not identified (held' '$D/REPORT.md' && grep -q '^| Ct | ' '$D/REPORT.md' && grep -q '^| model | paper |$' '$D/REPORT.md'"
# issue 35 item 8: a sentence on what the model cannot reproduce, from achieved.tsv
check "REPORT.md: 'What the model cannot reproduce here (|z| > 2): friction_angle (achieved ... deg against 50 +- 6, z = ...: too low)', and why" \
    sh -c "grep -q '^What the model cannot reproduce here (|z| > 2): .*friction_angle (achieved -*[0-9.e+-]* deg against 50 +- 6, z = -[0-9.e+]*: too low)' '$D/REPORT.md' &&
           grep -q 'The friction angle is out of reach: the seeds. mean confined peak rises only' '$D/REPORT.md'"
check "REPORT.md: the sentence names exactly the targets with |z| > 2 of achieved.tsv" \
    sh -c "test \"\$(awk -F'\t' 'NR>1 && \$4!=\"nan\" && (\$8>2 || \$8<-2){print \$1}' '$D/achieved.tsv' | sort | tr '\n' ' ')\" = \"\$(grep '^What the model cannot reproduce' '$D/REPORT.md' | grep -o '[a-z_0-9@.]* (achieved' | sed 's/ (achieved//' | sort | tr '\n' ' ')\""
check "REPORT.md: the sentence's counts are the summary's (seeds with an angle: N of 2 (negative: M), without: K; N + K = 2)" \
    sh -c "grep -q 'seeds with an angle: $(stat_of friction_angle_seeds "$D/summary.tsv") of 2 (negative: $(stat_of friction_angle_seeds_negative "$D/summary.tsv")), without: $(stat_of friction_angle_seeds_none "$D/summary.tsv") (Confined' '$D/REPORT.md' &&
           test $(( $(stat_of friction_angle_seeds "$D/summary.tsv") + $(stat_of friction_angle_seeds_none "$D/summary.tsv") )) -eq 2"
check "make calibrate ROCK=berea: calibration.png, envelope.png (friction target) and k-pressure.png complete" \
    "$PYTHON" "$TESTS/png_pixel.py" --whole "$D/calibration.png" "$D/envelope.png" "$D/k-pressure.png"
check "calibration.gp: a z beyond 2 in its own red series with its value, the band |z| <= 2 dashed (issue 35 item 6)" \
    sh -c "grep -q \"zbad(z) = abs(z) > 2\" '$D/calibration.gp' && grep -q \"(zbad(\\\$8) ? \\\$8 : NaN) with boxes lc rgb '#d62728' title 'beyond 2'\" '$D/calibration.gp' &&
           grep -q \"sprintf('z = %.1f'\" '$D/calibration.gp' && grep -q '2 with lines dt 2' '$D/calibration.gp'"
check "calibration.gp: the strain axis in per cent (100 x the strain, label '(%')" \
    sh -c "grep -q \"^set xlabel 'axial strain (%\" '$D/calibration.gp' && grep -q '100\*\\\$5 : NaN' '$D/calibration.gp'"
check "REPORT.md says the red bars are the z beyond 2" grep -q 'z of every target (red, with its value, beyond 2)' "$D/REPORT.md"
check "envelope.gp: the measured friction line of the target (UCS 78.4, phi 50 +- 6 deg)" \
    sh -c "grep -q '^ucs=78.4[0-9]*; phi=50; phisd=6' '$D/envelope.gp' && grep -q 'measured: UCS' '$D/envelope.gp'"
check "castlegate seeds.tsv: no physical number for the unidentified ucs_MPa, tensile_MPa; k0_mD a number; e50_GPa the held stiffness scale's (issue 35 item 8)" \
    awk -F'\t' 'NR==1{for(i=1;i<=NF;i++) c[$i]=i; next} { if ($c["ucs_MPa"]!="nan" || !($c["e50_GPa"] > 0) || $c["tensile_MPa"]!="nan" || !($c["k0_mD"] > 0)) bad=1 } END{exit bad || NR<2}' cg/seeds.tsv

# ---- make bench's Berea calibration (pipelines/bench-calibrate.sh), at a tiny size ----
SEEDS=1-2 GRAINS=200 OUT=$PWD/bench bash "$ROOT/pipelines/bench-calibrate.sh" > bench.out 2> bench.err
check "bench-calibrate.sh: exit 0, the wall time and a z per Berea target" \
    sh -c "test $? -eq 0 && grep -q '^calibrate berea: seeds 1-2, 200 grains: wall [0-9.]* s, cpu' bench.out && test \$(grep -c ' z [-+]' bench.out) -eq 3"

# ---- issue 35 item 8: a seed without a load-bearing path is left out, the run goes on ----
BR=$FIXTURES/rocks/berea.rock
mkdir -p lo # the summary where calibrate-report.sh reads it
"$C" --grains 150 --seeds 1-4 --max-evals 4 --out lo --material lo/material.txt "$BR" > lo/summary.tsv 2> lo.err; rc=$?
check "berea, 150 grains, seeds 1-4: exit $rc (0; before: 3, seed 1 has no load-bearing path)" test $rc -eq 0
check "stderr: 'calibrate: left out of the ensemble: seed 1, unconfined test: no load-bearing path: ... (the results are over the other 3 of 4 seeds)'" \
    grep -qx "calibrate: left out of the ensemble: seed 1, unconfined test: no load-bearing path: no load-bearing grain is bonded to the top platen (the results are over the other 3 of 4 seeds)" lo.err
check "summary: seeds 4, seeds_left_out 1, seeds_used 3, one left_out line naming seed 1" \
    test "$(stat_of seeds lo/summary.tsv) $(stat_of seeds_left_out lo/summary.tsv) $(stat_of seeds_used lo/summary.tsv) $(grep -c '^left_out	seed 1, unconfined test: no load-bearing path' lo/summary.tsv)" = "4 1 3 1"
check "seeds.tsv: 3 rows, specimens 1 2 3 (none for seed 1, specimen 0)" \
    test "$(awk -F'\t' 'NR>1{printf "%s ", $1}' lo/seeds.tsv)" = "1 2 3 "
check "confined.tsv: 9 rows (3 seeds x 3 tests), none for specimen 0" \
    awk -F'\t' 'NR>1{n++; if ($1==0) bad=1} END{exit bad || n!=9}' lo/confined.tsv
check "the friction counts add up to the 3 seeds used, and seeds_no_friction_angle = seeds_q_not_positive = friction_angle_seeds_none" \
    test "$(( $(stat_of friction_angle_seeds lo/summary.tsv) + $(stat_of friction_angle_seeds_none lo/summary.tsv) ))/$(stat_of seeds_no_friction_angle lo/summary.tsv)/$(stat_of seeds_q_not_positive lo/summary.tsv)" = "3/$(stat_of friction_angle_seeds_none lo/summary.tsv)/$(stat_of friction_angle_seeds_none lo/summary.tsv)"
check "... and agree with seeds.tsv, confined.tsv and the mean (one rule)" cal_agree_check lo/summary.tsv lo
check "material.txt: calibrated on '3 seeds (1 more left out: no load-bearing path) of 150 grains'" \
    grep -q '^# calibrated by calibrate to .*: misfit .* 3 seeds (1 more left out: no load-bearing path) of 150 grains' lo/material.txt
bash "$ROOT/pipelines/calibrate-report.sh" "$BR" lo 1-4 150 lo/material.txt > lo.md
check "REPORT.md names the seed left out" \
    grep -q '^Rock file .*; 4 specimens (seeds 1-4) (1 left out, the results over the other 3: seed 1, unconfined test: no load-bearing path' lo.md
expect_fail 3 "calibrate: every seed was left out of the ensemble (seed 1, unconfined test: no load-bearing path: no load-bearing grain is bonded to the top platen" \
    "$C" --grains 150 --seeds 1 --max-evals 2 "$BR"
expect_fail 3 "calibrate: every seed was left out of the ensemble (seed 1, unconfined test: no load-bearing path" \
    "$C" --predict t2.txt --grains 150 --seeds 1

# ---- issue 35 item 8: a calibrated material records its model as a key ----
printf 'demrock-rock 1\nmodel frictional\ntarget ucs 20 2 MPa lab\n' > frm.rock
"$C" --grains 150 --seeds 2-3 --max-evals 2 --material frm.txt frm.rock > frm.tsv
check "a frictional calibration's material file has the line 'model frictional' (line 3), no comment for it" \
    sh -c "test \"\$(grep -n '^model ' frm.txt)\" = '3:model frictional' && ! grep -q '^#.*model' frm.txt"
check "a paper calibration's has 'model paper'" grep -qx 'model paper' lo/material.txt
"$BIN/pack" --grains 150 --seed 2 | "$BIN/cement" > c150.dem
"$BIN/assemble" --material frm.txt c150.dem > a_fr.dem
"$BIN/assemble" --model frictional --material frm.txt c150.dem > a_fr2.dem
grep -v '^history' a_fr.dem > a_fr.nh; grep -v '^history' a_fr2.dem > a_fr2.nh
check "assemble --material frm.txt: the frictional model (material_model frictional), the same stream as with --model frictional" \
    sh -c "grep -qx 'material_model frictional' a_fr.dem && cmp -s a_fr.nh a_fr2.nh"
expect_fail 2 "assemble: --model paper: the material file frm.txt:3 is calibrated for model frictional (leave out --model, or give --model frictional)" \
    "$BIN/assemble" --model paper --material frm.txt c150.dem
grep -v '^model ' frm.txt > old.txt
"$BIN/assemble" --material old.txt c150.dem > a_old.dem
"$BIN/assemble" --model frictional --material old.txt c150.dem > a_oldf.dem
grep -v '^history' a_oldf.dem > a_oldf.nh
check "a material file without the line (older ones) reads as before: the paper model, and --model frictional applies to it" \
    sh -c "! grep -q '^material_model' a_old.dem && cmp -s a_oldf.nh a_fr.nh"
printf 'demrock-material 1\nmodel plastic\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' > badmodel.txt
expect_fail 1 "assemble: badmodel.txt:2: model must be paper, frictional or flat-joint, not 'plastic'" "$BIN/assemble" --material badmodel.txt c150.dem
printf 'demrock-material 1\nmodel paper\nmodel frictional\nE 200\nG 400\nCt 10\nCs 20\nCg 80\n' > twomodel.txt
expect_fail 1 "assemble: twomodel.txt:3: key model given twice" "$BIN/assemble" --material twomodel.txt c150.dem
"$C" --predict frm.txt --grains 150 --seeds 2 > pfr.tsv
check "calibrate --predict frm.txt: the file's model (summary: model frictional)" test "$(stat_of model pfr.tsv)" = frictional
expect_fail 2 "calibrate: --model paper: the material file frm.txt:3 is calibrated for model frictional" \
    "$C" --predict frm.txt --model paper --grains 150 --seeds 2
