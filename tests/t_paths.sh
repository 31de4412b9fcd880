# SPDX-License-Identifier: GPL-2.0-or-later
# Stress paths (issue 17, docs/MODEL-mechanics.md "Non-proportional
# loading", docs/FORMAT.md "Path files"): constant confinement against the
# proportional solution at the matching stresses (1e-10), the same loading
# as a path file, hydrostatic = biaxial at ratio 1, update mode = --exact
# over 300 events of a confined run, --check on a confined run and on a
# multi-stage path, contact events counted and not cracks, and every bad
# input of the new options and of the path file.
. "$TESTS/lib.sh"
events() { awk '/^section /{f=($2=="events"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f' "$1"; }
# displacements of frame F (grain ux uy rot), one line per grain
frame_disp() { awk -v F="$2" '/^section /{f=($2=="displacements"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f&&$1==F{print $3, $4, $5}' "$1"; }
header() { awk -v k="$2" '$1==k{print $2; exit} /^end_header/{exit}' "$1"; }

"$BIN/assemble" --loading confined --confinement 3 "$FIXTURES/cement_small.dem" >conf.dem
check "assemble --loading confined: header loading confined, loading_confinement 3" \
    test "$(header conf.dem loading) $(header conf.dem loading_confinement)" = "confined 3"
"$BIN/assemble" "$FIXTURES/cement_small.dem" >bi.dem
check "a biaxial stream has no loading_confinement key" test -z "$(header bi.dem loading_confinement)"

# 1. the hand-made (checked-in, 39 grains) specimen under confinement 3: the
# state of its first event is the proportional one at the same stresses
"$BIN/load-step" --events 1 conf.dem >c1.dem
events c1.dem >c1.tsv
sa=$(cut -f3 c1.tsv); sl=$(cut -f4 c1.tsv); lam=$(cut -f2 c1.tsv)
check "confined: first event above lambda 0 (no cascade at S = 3: $lam), lateral stress held at 3" \
    awk -v l="$lam" -v s="$sl" 'BEGIN{exit !(l > 0 && s == 3)}'
ratio=$(awk -v a="$sa" -v b="$sl" 'BEGIN{printf "%.17g", a/b}')
"$BIN/assemble" --ratio "$ratio" "$FIXTURES/cement_small.dem" | "$BIN/load-step" --events 1 >p1.dem
events p1.dem >p1.tsv
P=$(cut -f2 p1.tsv)
W=$(awk -v a="$sa" -v l="$lam" -v s=3 'BEGIN{printf "%.17g", l/(a-s)}')
# the proportional frame scaled to the load sa W
frame_disp c1.dem 1 >dc.txt
frame_disp p1.dem 1 | awk -v k="$(awk -v a="$sa" -v w="$W" -v p="$P" 'BEGIN{printf "%.17g", a*w/p}')" '{printf "%.17g %.17g %.17g\n", $1*k, $2*k, $3*k}' >dp.txt
d=$(paste -d' ' dc.txt dp.txt | awk '{for(i=1;i<=3;i++){d=$i-$(i+3); if(d<0)d=-d; if(d>w)w=d; a=$(i+3); if(a<0)a=-a; if(a>s)s=a}} END{printf "%.3g", w/s}')
check "confined state at event 1 = proportional state at ratio $ratio scaled to its stresses ($d <= 1e-10)" \
    awk -v d="$d" 'BEGIN{exit !(d <= 1e-10)}'
check "...and the proportional run fails the same element first at the load sa W (1e-10)" \
    test "$(cut -f8,9 c1.tsv)" = "$(cut -f8,9 p1.tsv)" -a "$(close_rel "$P" "$(awk -v a="$sa" -v w="$W" 'BEGIN{printf "%.17g", a*w}')" 1e-10 && echo y)" = y

# 2. --loading confined = the path "hold S S, axial none"
printf 'kind\tuntil\ttarget\nhold\t3\t3\naxial\tnone\t-\n' >c3.tsv
"$BIN/load-step" --events 40 conf.dem >a.dem
"$BIN/load-step" --events 40 --path c3.tsv bi.dem >b.dem
check "confined 3 = path 'hold 3 3, axial none': the same events" cmp -s <(events a.dem) <(events b.dem)
check "...and the same displacements" cmp -s <(frame_disp a.dem 40) <(frame_disp b.dem 40)

"$BIN/assemble" --loading confined --confinement 5 "$FIXTURES/cement_small.dem" | "$BIN/load-step" --events 40 --confinement 3 >o.dem
check "load-step --confinement 3 on a stream assembled at 5 = assembled at 3" cmp -s <(events a.dem) <(events o.dem)

# 3. hydrostatic is the biaxial case at ratio 1
"$BIN/assemble" --loading hydrostatic "$FIXTURES/cement_small.dem" | "$BIN/load-step" >h.dem
"$BIN/assemble" --ratio 1 "$FIXTURES/cement_small.dem" | "$BIN/load-step" >r1.dem
check "hydrostatic = biaxial --ratio 1: same events" cmp -s <(events h.dem) <(events r1.dem)
check "hydrostatic: axial stress = lateral stress at every event" awk -F'\t' '$3!=$4{bad=1} END{exit bad}' <(events h.dem)

# 4. update mode vs --exact over 300 events of a confined run (1100 grains)
"$BIN/pack" --grains 1100 --seed 3 | "$BIN/cement" | "$BIN/assemble" --loading confined --confinement 2 >big.dem
"$BIN/load-step" --events 300 --frames-every 0 --stats big.dem >upd.dem 2>upd.txt
"$BIN/load-step" --events 300 --frames-every 0 --exact big.dem >exa.dem
events upd.dem >u.tsv; events exa.dem >x.tsv
check "confined update run: 300 events" test "$(wc -l <u.tsv)" -eq 300 -a "$(wc -l <x.tsv)" -eq 300
check "update vs exact: same elements and modes" test "$(cut -f1,8,9 u.tsv | md5sum)" = "$(cut -f1,8,9 x.tsv | md5sum)"
worst=$(paste u.tsv x.tsv | awk -F'\t' '{d=$2-$14; if(d<0)d=-d; s=$14<0?-$14:$14; r=(s>0)?d/s:d; if(r>w)w=r} END{printf "%.3g", w}')
check "update vs exact: load factors agree ($worst <= 1e-8)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'
check "update run used the correction solve ($(stat_of correction_solves upd.txt))" test "$(stat_of correction_solves upd.txt)" -gt 100
check "...with contact events among them ($(stat_of contact upd.txt): the one-vector correction of both loads)" test "$(stat_of contact upd.txt)" -gt 10
# the bonds a trace's contact events flipped go back to their sides before
# the restart's solve (flip_back): the sides still consistent at lambda 0
# after every restart (--check), the same events, and a restart that needs
# no second solve in most traces (main: 83 status iterations in 105
# restarts with 195 contact events; now 9)
"$BIN/load-step" --events 300 --frames-every 0 --check --stats big.dem >chk.dem 2>chk.txt
check "confined --check over 300 events (sides consistent at every restart): exit 0" test $? -eq 0
check "...the events of the run without --check" cmp -s <(events chk.dem) u.tsv
si=$(stat_of status_iterations chk.txt); nb=$(stat_of batches chk.txt)
check "a restart is one solve: status iterations ($si) <= restarts ($nb) / 4" test "$si" -le $((nb / 4))

# 5. --check on a confined run with a cascade and on a multi-stage path
"$BIN/load-step" --check --stats --until-post-peak 0.5 conf.dem >ck.dem 2>ck.txt
check "confined --check to 50% post-peak: exit 0" test $? -eq 0
for k in contact cascade stages; do check "stats key $k (non-proportional runs)" grep -q "^$k	" ck.txt; done
check "no key contact in a proportional run's stats" test -z "$("$BIN/load-step" --stats --events 3 bi.dem 2>&1 >/dev/null | grep '^contact	')"
printf 'kind\tuntil\ttarget\nhydrostatic\tstress\t4\naxial\tfailures\t8\nunload-axial\tstress\t5\nlateral\tstress\t7\naxial\tnone\t-\n' >lab.tsv
"$BIN/load-step" --check --stats --path lab.tsv bi.dem >lab.dem 2>lab.txt
rc=$?
check "lab path with --check: exit 0 or 3 (collapse at the end) ($rc)" test $rc -eq 0 -o $rc -eq 3
events lab.dem >lab.tsv.ev
n=$(wc -l <lab.tsv.ev)
nc=$(awk -F'\t' '$9==5' lab.tsv.ev | wc -l)
check "a path run records its stages in the header key load_path" \
    test "$(header lab.dem load_path)" = "hold:0:0;hydrostatic:stress:4;axial:failures:8;unload-axial:stress:5;lateral:stress:7;axial:none:0"
"$BIN/dem-cat" --section stages lab.dem >stages.tsv
check "the stages section: 4 stage ends; stage 1 ends at mean stress 4, stage 3 at axial 5, stage 4 at lateral 7" \
    awk -F'\t' 'NR==1{next} {n++} n==1&&!($4==4&&$5==4){bad=1} n==3&&$4!=5{bad=1} n==4&&!($4==5&&$5==7){bad=1} END{exit bad||n!=4}' stages.tsv
check "stage 3 (unloading to axial 5) ends below the strain of stage 2's end (secant unloading)" \
    awk -F'\t' 'NR==3{e2=$6} NR==4{e3=$6} END{exit !(e3 < e2)}' stages.tsv
check "load-step --confinement 3 records it in loading_confinement" test "$(header o.dem loading_confinement)" = 3
check "lab path: all 4 stage ends passed ($(stat_of stages lab.txt)), contact events ($nc) counted in the stats" \
    test "$(stat_of stages lab.txt)" -eq 4 -a "$(stat_of contact lab.txt)" -eq "$nc" -a "$nc" -gt 0
check "tensile + shear + grain + contact = events ($n)" \
    test $(($(stat_of tensile lab.txt) + $(stat_of shear lab.txt) + $(stat_of grain lab.txt) + nc)) -eq "$n"
check "lab path: a hold stage ramps only its own stress (lateral 4 in stage 2, axial 5 after the unloading)" \
    awk -F'\t' 'NR<=8 && $4!=4 {bad=1} END{exit bad}' lab.tsv.ev
"$BIN/crack-stats" --stats lab.dem >/dev/null 2>cs.txt
check "crack-stats: contact events are not cracks ($(stat_of cracks cs.txt) = $n - $nc)" test "$(stat_of cracks cs.txt)" -eq $((n - nc))

# 6. bad input: the options
expect_fail 2 "--confinement needs --loading confined" "$BIN/assemble" --confinement 2 "$FIXTURES/cement_small.dem"
expect_fail 2 "confinement" "$BIN/assemble" --loading confined --confinement -1 "$FIXTURES/cement_small.dem"
expect_fail 2 "--confinement needs a stream assembled with --loading confined" "$BIN/load-step" --confinement 2 bi.dem
expect_fail 2 "--confinement and --path exclude each other" "$BIN/load-step" --confinement 2 --path c3.tsv conf.dem
expect_fail 2 "--path and --control displacement are two controls of one load" \
    "$BIN/load-step" --geometry updated --control displacement --until-strain 0.001 --path c3.tsv bi.dem
"$BIN/assemble" --loading uniaxial-axial "$FIXTURES/cement_small.dem" >ua.dem
expect_fail 2 "--path needs a stream assembled with --loading biaxial, hydrostatic or confined" "$BIN/load-step" --path c3.tsv ua.dem
expect_fail 1 "cannot open path file nope.tsv" "$BIN/load-step" --path nope.tsv bi.dem
sed '/^loading_confinement/d' conf.dem >noconf.dem
expect_fail 1 "missing header key loading_confinement" "$BIN/load-step" noconf.dem
sed 's/^loading_confinement 3$/loading_confinement -3/' conf.dem >negconf.dem
expect_fail 1 "bad loading header: the confinement must be >= 0 and finite" "$BIN/load-step" negconf.dem
# the stability check is built for proportional loading only: refused, not ignored
expect_fail 2 "--stability-every runs under proportional loading only" "$BIN/load-step" --stability-every 1 conf.dem
printf 'kind\tuntil\ttarget\naxial\tnone\t-\n' >stab.tsv
expect_fail 2 "--stability-every runs under proportional loading only" "$BIN/load-step" --stability-every 1 --path stab.tsv bi.dem
# the path file: each error names file:line
bad() { printf "$2" >"$1.tsv"; expect_fail 1 "$1.tsv:$3" "$BIN/load-step" --path "$1.tsv" bi.dem; }
bad header 'stage\tuntil\ttarget\naxial\tnone\t-\n' "1: expected the header line"
bad fields 'kind\tuntil\ttarget\naxial\tnone\n' "2: expected 3 tab-separated fields"
bad kind 'kind\tuntil\ttarget\n# a comment\ntriaxial\tstress\t5\n' "3: unknown stage kind 'triaxial'"
bad until 'kind\tuntil\ttarget\naxial\tstrain\t0.01\n' "2: unknown until 'strain'"
bad target 'kind\tuntil\ttarget\naxial\tstress\t1e400\n' "2: bad target stress '1e400'"
bad count 'kind\tuntil\ttarget\naxial\tfailures\t2.5\n' "2: bad failure count '2.5'"
bad monotone 'kind\tuntil\ttarget\naxial\tstress\t10\nlateral\tstress\t2\nunload-axial\tstress\t12\n' "4: non-monotone target: axial stress 12 is not below the stage's start 10"
bad afternone 'kind\tuntil\ttarget\naxial\tnone\t-\naxial\tstress\t3\n' "3: a stage after one ramped until none"
bad holdlate 'kind\tuntil\ttarget\naxial\tstress\t3\nhold\t1\t1\n' "3: a hold row may only be the first stage"
bad nostage 'kind\tuntil\ttarget\n' " no stages after the header line"
# a target behind the start known only at run time (after a failure count)
printf 'kind\tuntil\ttarget\naxial\tfailures\t3\nunload-axial\tstress\t1000\n' >late.tsv
expect_fail 1 "late.tsv:3: non-monotone target: the stress 1000 is not below the stage's start" "$BIN/load-step" --path late.tsv bi.dem
