# SPDX-License-Identifier: GPL-2.0-or-later
# The model at the edges of its parameters (issue 7): each case either
# gives a correct result (residual within tolerance, equilibrium held with
# --check, finite permeability with balanced flow) or stops with a clear
# message and its own exit status (3 collapse, 4 numerically singular);
# never NaN, never a hang (every run has a time limit).  Also the new knobs
# of load-step: --batch-tol, --frames-at, --rcond-min / --rcond-drop.
. "$TESTS/lib.sh"
sec() { "$BIN/dem-cat" --section "$2" "$1"; }
# finite FILE: no nan or inf anywhere in the (text) stream's data
finite() { ! grep -qiE '(^|[[:space:]])[-+]?(nan|inf)' "$1"; }
# ls_run NAME ARGS... : load-step with a 60 s limit (input: the last
# argument); sets RC, writes NAME.out and NAME.st
ls_run() {
    local name=$1; shift
    timeout 60 "$BIN/load-step" --stats --format text "$@" >"$name.out" 2>"$name.st"
    RC=$?
}
status_ok() { # RC in {0, 3, 4}; non-zero with a message
    case $RC in
    0) return 0 ;;
    3) grep -q "collapsed\|no load-bearing path" "$1.st" ;;
    4) grep -q "numerically singular" "$1.st" ;;
    *) return 1 ;;
    esac
}

"$BIN/pack" --seed 1 --width 4 --height 8 >p.dem
"$BIN/cement" p.dem >c.dem
"$BIN/assemble" c.dem >a.dem
nb=$(section_count c.dem bonds)

# 1. l_min down to 1e-9 of the grain size (0.5 mm): stiffness contrast > 1e8
for lm in 5e-3 5e-6 5e-10; do
    "$BIN/cement" --l-min "$lm" --stats p.dem 2>cst.txt | "$BIN/assemble" >lm.dem
    ls_run lm --check --events 40 lm.dem
    check "l_min $lm: 40 events with --check (exit $RC)" test "$RC" -eq 0 -a "$(section_count lm.out events)" -eq 40
    check "l_min $lm: finite output" finite lm.out
done
con=$(stat_of stiffness_contrast cst.txt)
check "l_min 5e-10 gives a stiffness contrast > 1e8 ($con)" awk -v c="$con" 'BEGIN{exit !(c > 1e8)}'

# 2. residual stiffness of failed bonds 1e-3 .. 1e-12, run to the end
for res in 1e-3 1e-6 1e-9 1e-12; do
    "$BIN/assemble" --residual "$res" c.dem >r.dem
    ls_run r --check r.dem
    check "residual $res: ends with 0, 3 or 4 and a message (exit $RC, $(stat_of stop r.st))" status_ok r
    check "residual $res: every event written ($(stat_of events r.st))" test "$(section_count r.out events)" -eq "$(stat_of events r.st)"
    check "residual $res: finite output" finite r.out
done
# the smallest residual stops on the compliance rule or the condition, not
# by a wrong answer: the load carried by failed bonds is a collapse
"$BIN/pack" --seed 1 | "$BIN/cement" | "$BIN/assemble" --residual 1e-12 >r12.dem
ls_run r12 --check --frames-every 0 r12.dem
check "residual 1e-12, 650 grains: exit 3, load carried by failed bonds" \
    sh -c "test $RC -eq 3 && grep -q 'carried by failed bonds' r12.st"
check "residual 1e-12: compliance ratio > 1/sqrt(1e-12) reported" awk -v c="$(stat_of max_compliance_ratio r12.st)" 'BEGIN{exit !(c > 1e6)}'

# 3. E/G from 1e-3 to 1e3
for eg in "0.4 400" "400 0.4" "200 400"; do
    set -- $eg
    "$BIN/assemble" --E "$1" --G "$2" c.dem >eg.dem
    ls_run eg --check --events 30 eg.dem
    check "E/G = $1/$2: 30 events with --check (exit $RC)" test "$RC" -eq 0 -a "$(section_count eg.out events)" -eq 30
done

# 4. strengths: the first failure a grain fracture; every bond at once;
# every grain crushed; every bond broken
"$BIN/assemble" --Cg 0.01 c.dem >g.dem
ls_run g --check --events 5 g.dem
check "Cg 0.01: the first failure is a grain fracture" \
    test "$(sec g.out events | awk -F'\t' 'NR==2{print $9}')" = 3
ls_run all --batch-tol 1e300 a.dem
check "every element at once (--batch-tol 1e300): one batch, collapse (exit $RC)" \
    sh -c "test $RC -eq 3 && test $(stat_of batches all.st) -eq 1"
check "every element at once: finite output" finite all.out
"$BIN/assemble" --Cg 0.01 --Ct 1e6 --Cs 1e6 c.dem >crush.dem
ls_run crush --batch-tol 1e300 crush.dem
nlb=$(sec crush.out skeleton | awk -F'\t' 'NR>1 && $3==0' | wc -l)
# a grain without a compressive bond force cannot fracture (Eq. 3)
check "every grain crushed: $(stat_of grain crush.st) fractures of $nlb load-bearing grains (>= 90 %), exit $RC" \
    sh -c "test $RC -eq 3 && test $(( 10 * $(stat_of grain crush.st) )) -ge $(( 9 * nlb ))"
"$BIN/assemble" --Ct 1e-3 --Cs 1e-3 --Cg 1e9 c.dem >brk.dem
ls_run brk --check brk.dem
check "every bond breaks in turn: ends by collapse (exit $RC)" \
    sh -c "test $RC -eq 3 && grep -q collapsed brk.st"
check "every bond breaks: events <= bonds + grains ($(stat_of events brk.st) <= $nb + $(section_count c.dem grains))" \
    test "$(stat_of events brk.st)" -le $((nb + $(section_count c.dem grains)))
check "every bond breaks: finite output" finite brk.out

# 5. a specimen one grain wide (a column of grains between the side platens)
"$BIN/pack" --seed 3 --width 0.62 --height 6 --density 0.5 >col.dem 2>col.err
RC=$?
if [ $RC -eq 0 ]; then
    "$BIN/cement" col.dem | "$BIN/assemble" >cola.dem 2>cola.st
    RC=$?
    if [ $RC -eq 0 ]; then
        ls_run colr --check cola.dem
        check "one grain wide: load-step ends with 0, 3 or 4 and a message (exit $RC)" status_ok colr
        check "one grain wide: finite output" finite colr.out
    else
        check "one grain wide: assemble refuses with exit 3 and a message ($RC)" \
            sh -c "test $RC -eq 3 && grep -q 'no load-bearing path' cola.st"
    fi
else
    notok "one grain wide: pack failed ($(cat col.err))"
fi

# 6. 10^6 events on a small specimen: ends by a stop rule, quickly
t0=$(date +%s.%N)
ls_run many --events 1000000 --frames-every 0 a.dem
t1=$(date +%s.%N)
dt=$(echo "$t1 - $t0" | bc)
check "10^6 events asked: stops by a rule (exit $RC, $(stat_of events many.st) events, $(stat_of stop many.st)) in $dt s" \
    sh -c "test $RC -eq 0 -o $RC -eq 3 && test $(stat_of events many.st) -lt 1000000"
check "10^6 events: under 20 s" awk -v t="$dt" 'BEGIN{exit !(t < 20)}'

# 7. conduits closing and the last inlet-outlet path lost: flow through
# the tool on a specimen loaded to collapse (Table 2 strengths), and with
# the last frame's grain displacements scaled by 1e4 (conduits close,
# L + dn <= 0)
ls_run coll --frames-every 10 a.dem
check "run to collapse: exit 3 ($RC)" test "$RC" -eq 3
timeout 60 "$BIN/flow" --stats coll.out >brkf.dem 2>brkf.st
RC=$?
check "flow after collapse: exit 0 ($RC)" test "$RC" -eq 0
check "flow after collapse: finite k" finite brkf.dem
bal=$(stat_of flow_balance brkf.st)
check "flow after collapse: balanced ($bal <= $BALANCE_LIMIT)" awk -v b="$bal" -v t="$BALANCE_LIMIT" 'BEGIN{exit !(b <= t)}'
last=$(($(section_count coll.out frames) - 1))
awk -v L="$last" 'BEGIN{FS=OFS="\t"} /^section /{split($0,w," "); s=w[2]; h=0; print; next}
    s=="displacements" && h<2 {h++; print; next}
    s=="displacements" && $1==L {$3*=1e4; $4*=1e4; $5*=1e4} {print}' coll.out >closed.dem
timeout 60 "$BIN/flow" --stats closed.dem >closedf.dem 2>closedf.st
RC=$?
check "flow, conduits closed: exit 0 ($RC)" test "$RC" -eq 0
check "flow, conduits closed: finite k" finite closedf.dem
kf=$(stat_of kyy_final closedf.st)
check "flow, conduits closed: k_final finite and >= 0 ($kf)" awk -v k="$kf" 'BEGIN{exit !(k >= 0 && k < 1e300)}'

# 8. very many updates without refactorization: the drift is measured and
# the residual tolerance bounds it by automatic refactorization
"$BIN/pack" --seed 2 | "$BIN/cement" | "$BIN/assemble" >d.dem
ls_run drift --refactor-every 2000000000 --residual-tol 1e-13 --frames-every 0 d.dem
check "refactor-every huge: ends (exit $RC) with $(stat_of events drift.st) events" status_ok drift
drift=$(stat_of max_update_residual drift.st); mr=$(stat_of max_residual drift.st)
fa=$(stat_of residual_floor_accepts drift.st)
check "drift measured: max update residual $drift > 0" awk -v d="$drift" 'BEGIN{exit !(d > 0)}'
check "residual refactorizations bound it: $(stat_of residual_refactorizations drift.st) refactorizations, max residual $mr (<= 1e-13 or at the rounding floor: $fa)" \
    awk -v r="$mr" -v f="$fa" 'BEGIN{exit !(r <= 1e-13 || f > 0)}'
ls_run nodrift --refactor-every 2000000000 --frames-every 0 --exact d.dem
check "refactor-every huge: the same events as --exact" \
    test "$(sec drift.out events | cut -f8,9 | md5sum)" = "$(sec nodrift.out events | cut -f8,9 | md5sum)"

# 9. the condition estimate: stop when singular, refactor when it drops
ls_run sing --rcond-min 0.5 a.dem
check "rcond-min 0.5: exit 4, numerically singular, rcond named (exit $RC)" \
    sh -c "test $RC -eq 4 && grep -q 'numerically singular.*rcond' sing.st"
check "rcond-min: the stream is still written (0 events)" test "$(section_count sing.out events)" = 0
ls_run drop --rcond-drop 0.999 --until-post-peak 0.5 a.dem
ls_run nodrop --until-post-peak 0.5 a.dem
check "rcond-drop 0.999: refactorizations on every drop ($(stat_of rcond_refactorizations drop.st))" \
    test "$(stat_of rcond_refactorizations drop.st)" -gt 0
check "rcond-drop: the same events" \
    test "$(sec drop.out events | cut -f8,9 | md5sum)" = "$(sec nodrop.out events | cut -f8,9 | md5sum)"
check "rcond and rcond_min reported, 0 < rcond_min <= rcond" \
    awk -v a="$(stat_of rcond_min drop.st)" -v b="$(stat_of rcond drop.st)" 'BEGIN{exit !(a > 0 && a <= b)}'

# 10. --batch-tol: 0 is the default; a tolerance fails several per solve
ls_run b0 --batch-tol 0 --until-post-peak 0.5 a.dem
check "batch-tol 0 = default: same events section" \
    test "$(sec b0.out events | md5sum)" = "$(sec nodrop.out events | md5sum)"
ls_run b2 --check --batch-tol 0.05 --until-post-peak 0.5 a.dem
check "batch-tol 0.05: fewer solves than events ($(stat_of batches b2.st) < $(stat_of events b2.st)), --check holds (exit $RC)" \
    sh -c "test $RC -eq 0 && test $(stat_of batches b2.st) -lt $(stat_of events b2.st)"
pk=$(stat_of peak_load_factor nodrop.st); pb=$(stat_of peak_load_factor b2.st)
check "batch-tol 0.05: peak within 20 % of the exact one ($pb vs $pk)" close_rel "$pb" "$pk" 0.2

# 11. --frames-at
ls_run fa --frames-every 0 --frames-at 0.5,0.9,post:0.7 --until-post-peak 0.5 a.dem
pk=$(stat_of peak_load_factor fa.st); pe=$(stat_of peak_event fa.st)
sec fa.out events | awk -F'\t' 'NR>1{print $1"\t"$2}' >ev.tsv
want=$(awk -F'\t' -v p="$pk" -v pe="$pe" '
    !a && $2 >= 0.5*p {a=$1} !b && $2 >= 0.9*p {b=$1}
    $1 > pe && !c && $2 <= 0.7*p {c=$1} {n=$1}
    END{s = "0 " a " " b " " pe " " c " " n; print s}' ev.tsv | tr ' ' '\n' | sort -n -u | tr '\n' ',')
got=$(sec fa.out frames | awk -F'\t' 'NR>1{print $2}' | tr '\n' ',')
check "frames-at 0.5,0.9,post:0.7: frames at events $got (want $want)" test "$got" = "$want"
expect_fail 2 "--frames-at" "$BIN/load-step" --frames-at 0.5,2 a.dem
expect_fail 2 "--frames-at" "$BIN/load-step" --frames-at post:1 a.dem
