# SPDX-License-Identifier: GPL-2.0-or-later
# Options beyond the paper's rules (docs/MODEL-frictional.md): assemble
# --contact / --contact-stiffness / --shear-softening and the load-step stop
# rules --post-peak-window / --until-strain.  The default stream is unchanged
# by them; --contact keeps the specimen stiff where the paper's rules let
# grains interpenetrate; equilibrium, residual and the tension / compression
# status hold at every event (--check); runs are deterministic.
. "$TESTS/lib.sh"
events() { awk '/^section /{f=($2=="events"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f' "$1"; }
nohist() { grep -v '^history ' "$1"; }

"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" >sp.dem
"$BIN/assemble" sp.dem >paper.dem
"$BIN/assemble" --contact sp.dem >contact.dem
"$BIN/assemble" --contact --shear-softening 3 sp.dem >soft.dem

# 1. the default stream carries no option key; explicit defaults are the default
check "default: no material_contact / material_shear_softening keys" \
    sh -c '! grep -q "^material_contact\|^material_shear_softening" paper.dem'
"$BIN/assemble" --shear-softening 0 --contact-stiffness 1 sp.dem >explicit.dem
nohist paper.dem >paper.nh; nohist explicit.dem >explicit.nh; nohist contact.dem >contact.nh
check "explicit defaults give the default stream (history line aside)" cmp -s paper.nh explicit.nh
check "... and --contact does not (the comparison can fail)" sh -c '! cmp -s paper.nh contact.nh'
check "--contact writes material_contact 1 and material_contact_stiffness 1" \
    sh -c 'grep -q "^material_contact 1$" contact.dem && grep -q "^material_contact_stiffness 1$" contact.dem'
check "--shear-softening 3 writes material_shear_softening 3" grep -q '^material_shear_softening 3$' soft.dem
"$BIN/load-step" --until-post-peak 0.5 paper.dem >p1.dem
awk '/^loading /{print; print "material_contact 0"; print "material_shear_softening 0"; next} {print}' paper.dem >keys0.dem
"$BIN/load-step" --until-post-peak 0.5 keys0.dem >p2.dem
check "keys 0 = the paper's rules: same events" test "$(events p1.dem | md5sum)" = "$(events p2.dem | md5sum)"
"$BIN/load-step" --until-post-peak 0.5 --post-peak-window 1 --until-strain 0 paper.dem >p3.dem
check "--post-peak-window 1 --until-strain 0 are the default stop (same bytes, history aside)" \
    test "$(nohist p1.dem | md5sum)" = "$(nohist p3.dem | md5sum)"

# 2. usage and data errors
expect_fail 2 "--contact-stiffness needs --contact" "$BIN/assemble" --contact-stiffness 2 sp.dem
expect_fail 2 "shear-softening" "$BIN/assemble" --shear-softening -1 sp.dem
expect_fail 2 "contact-stiffness" "$BIN/assemble" --contact --contact-stiffness 0 sp.dem
expect_fail 2 "post-peak-window" "$BIN/load-step" --post-peak-window 0 paper.dem
sed 's/^material_contact 1$/material_contact 2/' contact.dem >bad.dem
expect_fail 1 "contact must be 0 or 1" "$BIN/load-step" bad.dem

# 3. equilibrium, residual and consistent sides at every event (--check)
for f in contact soft; do
    "$BIN/load-step" --check --events 300 --frames-every 0 --stats $f.dem >$f.run 2>$f.st
    check "$f: 300 events with --check, exit 0" test $? -eq 0 -a "$(stat_of events $f.st)" -eq 300
    imb=$(stat_of max_imbalance $f.st); res=$(stat_of max_residual $f.st)
    check "$f: equilibrium at every event ($imb <= 1e-9)" awk -v v="$imb" 'BEGIN{exit !(v <= 1e-9)}'
    check "$f: residual at every event ($res <= 1e-10)" awk -v v="$res" 'BEGIN{exit !(v <= 1e-10)}'
    check "$f: contacts changed side (status iterations $(stat_of status_iterations $f.st) > 0)" \
        test "$(stat_of status_iterations $f.st)" -gt 0
done
"$BIN/load-step" --check --events 300 --frames-every 0 --exact soft.dem >softx.run
check "softening: update/downdate = --exact (same elements and modes)" \
    test "$(events soft.run | cut -f1,8,9 | md5sum)" = "$(events softx.run | cut -f1,8,9 | md5sum)"
worst=$(paste <(events soft.run) <(events softx.run) | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "softening: update vs exact load factors ($worst <= 1e-8)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'
rep=$(events soft.run | awk -F'\t' '$9==2{n[$8]++} END{for(k in n) if(n[k]>1) c++; print c+0}')
check "softening: some bonds fail in shear more than once ($rep)" test "$rep" -gt 0
most=$(events soft.run | awk -F'\t' '$9==2{n[$8]++} END{m=0; for(k in n) if(n[k]>m) m=n[k]; print m}')
check "softening 3: no bond fails in shear more than 3 times ($most)" test "$most" -le 3

# 4. strain: after 250 events the paper's rules let grains interpenetrate
# through broken bonds (secant compliance strain/lambda about 19 times the
# first event's on this specimen); contacts keep it near 4
compl() { events "$1" | awk -F'\t' 'NR==1{c0=$5/$2} {c=$5/$2} END{printf "%.4g", c/c0}'; }
maxeps() { events "$1" | awk -F'\t' '$5>m{m=$5} END{printf "%.4g", m}'; }
"$BIN/load-step" --events 250 --frames-every 0 paper.dem >p250.dem
"$BIN/load-step" --events 250 --frames-every 0 contact.dem >c250.dem
cp=$(compl p250.dem); cc=$(compl c250.dem)
check "paper's rules: secant compliance after 250 events $cp > 10" awk -v v="$cp" 'BEGIN{exit !(v > 10)}'
check "contact: secant compliance after 250 events $cc < 6" awk -v v="$cc" 'BEGIN{exit !(v < 6)}'
ep=$(maxeps p250.dem); ec=$(maxeps c250.dem)
check "contact: largest axial strain $ec < half the paper rules' $ep" awk -v a="$ec" -v b="$ep" 'BEGIN{exit !(a < 0.5*b)}'

# 5. determinism
"$BIN/load-step" --check --events 300 --frames-every 0 --stats soft.dem >soft2.run 2>/dev/null
check "softening + contact: same bytes twice" cmp -s soft.run soft2.run

# 6. stop rules
"$BIN/load-step" --until-strain 0.02 --frames-every 0 --stats contact.dem >us.dem 2>us.st
check "--until-strain: stop reason strain" test "$(stat_of stop us.st)" = strain
check "--until-strain 0.02: only the last event reaches it" \
    sh -c "$(declare -f events); events us.dem | awk -F'\t' '{n++; if(\$5>=0.02){if(hit)bad=1; hit=n}} END{exit !(hit==n && !bad)}'"
"$BIN/load-step" --until-post-peak 0.5 --post-peak-window 5 --frames-every 0 --stats paper.dem >pw.dem 2>pw.st
if [ "$(stat_of stop pw.st)" = post-peak ]; then
    check "--post-peak-window 5: the last 5 events after the peak are all <= 0.5 peak, the one before is not" \
        sh -c "$(declare -f events); events pw.dem | awk -F'\t' '{l[NR]=\$2; if(\$2>p){p=\$2; pe=NR}} END{n=NR; for(i=n-4;i<=n;i++) if(i<=pe || l[i]>0.5*p) exit 1; if(n-5>pe && l[n-5]<=0.5*p) exit 1}'"
else
    notok "--post-peak-window 5: run stopped by $(stat_of stop pw.st), not post-peak"
fi

# 7. --stats=FILE (issue 18 item 16): each tool's stats in its own file,
# nothing on stderr, stdout unchanged; plain --stats still on stderr
"$BIN/pack" --width 5 --height 10 --seed 2 --stats=s.pack | "$BIN/cement" --stats=s.cement |
    "$BIN/assemble" --stats=s.assemble >sf.dem 2>sf.err
check "3 tools with --stats=FILE: exit 0, stderr empty" test $? -eq 0 -a ! -s sf.err
check "--stats=FILE: pack's file has pack's keys (relax_steps, areal_density, grains as assemble's)" \
    test -n "$(stat_of relax_steps s.pack)" -a -n "$(stat_of areal_density s.pack)" -a \
    "$(stat_of grains s.pack)" = "$(stat_of grains s.assemble)"
check "--stats=FILE: cement's file has cement's keys only (coordination; no grains, relax_steps)" \
    test -n "$(stat_of coordination s.cement)" -a -z "$(stat_of grains s.cement)" -a -z "$(stat_of relax_steps s.cement)"
check "--stats=FILE: assemble's file has assemble's keys only (dofs, nnz_K; no coordination)" \
    test -n "$(stat_of dofs s.assemble)" -a -n "$(stat_of nnz_K s.assemble)" -a -z "$(stat_of coordination s.assemble)"
check "--stats=FILE: every line key<TAB>value, seconds once per file" \
    awk -F'\t' 'NF!=2{exit 1} $1=="seconds"{n[FILENAME]++} END{exit !(n["s.pack"]==1 && n["s.cement"]==1 && n["s.assemble"]==1)}' s.pack s.cement s.assemble
grep -v '^history' sf.dem >sf.nh
check "--stats=FILE: the stream is the one without it (history aside)" cmp -s sf.nh paper.nh
"$BIN/pack" --width 5 --height 10 --seed 2 --stats >/dev/null 2>plain.err
check "plain --stats unchanged: the same keys on stderr" test "$(cut -f1 plain.err)" = "$(cut -f1 s.pack)"
for t in load-step flow crack-stats dem-cat; do
    case $t in
        load-step) a="--events 3" ;; flow) a="" ;; crack-stats) a="" ;; dem-cat) a="" ;;
    esac
    in=sf.dem; [ "$t" = flow ] || [ "$t" = crack-stats ] && in=l3.dem
    [ "$t" = load-step ] && { "$BIN/load-step" --events 3 sf.dem >l3.dem; }
    # shellcheck disable=SC2086
    "$BIN/$t" $a --stats="s.$t" "$in" >/dev/null 2>e.$t
    check "$t --stats=FILE: exit 0, stats in the file ($(wc -l <s.$t) lines), stderr empty" \
        test $? -eq 0 -a -s "s.$t" -a ! -s "e.$t"
done
expect_fail 1 "pack: cannot write the stats file nodir/s.txt: No such file or directory" \
    "$BIN/pack" --stats=nodir/s.txt
expect_fail 1 "pack: error writing the stats file /dev/full: No space left on device" \
    "$BIN/pack" --stats=/dev/full
expect_fail 2 "option --stats=FILE needs a file name after '='" "$BIN/pack" --stats=
expect_fail 2 "unexpected argument 's.txt' (to write the stats to a file: --stats=s.txt)" \
    "$BIN/pack" --stats s.txt
"$BIN/load-step" --help >ls.help
check "load-step --help: --frames-every N says every N events" grep -q -- '--frames-every N .*every N events' ls.help
check "load-step --help: --until-post-peak X defines its factor (X x peak)" \
    grep -q -- '--until-post-peak X .*<= X x peak, X this option' ls.help
"$BIN/assemble" --help >as.help
check "assemble --help: platens frictional with --platen-friction, not 'rigid and frictionless'" \
    sh -c "grep -q 'frictionless unless --platen-friction makes their contacts frictional' as.help && ! grep -q 'rigid and frictionless' as.help"
check "--help shows --stats[=FILE] for every tool" \
    sh -c 'for t in pack cement assemble load-step flow crack-stats dem-cat; do "$BIN/$t" --help | grep -q -- "--stats\[=FILE\]" || exit 1; done'
