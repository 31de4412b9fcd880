# SPDX-License-Identifier: GPL-2.0-or-later
# Helpers for shell tests (sourced): ok/not ok lines counted by tests/run.sh.
# $BIN, $FIXTURES, $TESTS, $PYTHON are set by the runner.
set -u
ok()    { echo "ok - $*"; }
notok() { echo "not ok - $*"; }
check() { local what=$1; shift; if "$@"; then ok "$what"; else notok "$what"; fi; }
# The test's scratch folder (LIB_TMP, outside the test's own folder, gone
# when the test ends) for expect_fail's captures; the EXIT trap also ends
# the python server of py_serve.
LIB_TMP=$(mktemp -d "${TMPDIR:-/tmp}/dem-lib.XXXXXX")
lib_exit() { if [ -n "${PY_PID:-}" ]; then py_serve_end; fi; rm -rf "$LIB_TMP"; }
trap lib_exit EXIT
# has_fixed FILE STRING: grep -qF -- STRING FILE, by bash itself where it
# is the same (one non-empty pattern, a file without NUL bytes: a line
# holds it iff the file does); grep otherwise (a STRING of several lines
# is several patterns, any of which may match)
has_fixed() {
    local text=
    if [ -n "$2" ] && [[ $2 != *$'\n'* ]] && ! IFS= read -r -d '' text <"$1"; then
        [[ $text == *"$2"* ]]
    else
        grep -qF -- "$2" "$1"
    fi
}
# expect_fail STATUS SUBSTRING CMD...: CMD exits with STATUS, its stderr
# contains SUBSTRING, and its stdout is empty.  (Matched by has_fixed: a
# few hundred calls in the suite, each mktemp, grep and rm a process.)
expect_fail() {
    local want=$1 msg=$2; shift 2
    local out=$LIB_TMP/ef.out err=$LIB_TMP/ef.err rc
    "$@" >"$out" 2>"$err"; rc=$?
    if [ "$rc" -eq "$want" ] && has_fixed "$err" "$msg" && [ ! -s "$out" ]; then
        ok "fails ($want, '$msg'): $*"
    else
        notok "expected exit $want with '$msg' and empty stdout: $* -> exit $rc, stderr: $(head -c 300 "$err"), stdout bytes: $(wc -c <"$out")"
    fi
}
# close_rel A B TOL: |A-B| <= TOL*|B|
close_rel() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN{d=a-b; if(d<0)d=-d; s=b<0?-b:b; if(s<1e-300)s=1e-300; exit !(d<=t*s)}'; }
# stat_of KEY FILE: value of a --stats line
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
# Flow-balance limit for real (packed and damaged) specimens: 1e-10, the
# target of issue 4, under valgrind too (flow's refinement is plain double
# arithmetic since it refines on the flux residual, docs/MODEL-flow.md).
BALANCE_LIMIT=1e-10
# section_rows SECTION FILE: the data rows of a text stream's section
# (after its names and types lines)
section_rows() { awk -v s="$1" '$1=="section"{on=($2==s); skip=2; next} $1=="end_stream"{on=0}
                                on{ if (skip>0) {skip--; next} print }' "$2"; }
# section_count FILE SECTION: the row count a text stream declares for it
section_count() { awk -v s="$2" '$1=="section" && $2==s {print $3}' "$1"; }
# header_value KEY FILE: the value of a header key of a text stream
header_value() { awk -v k="$1" '$1==k{print $2; exit} $1=="end_header"{exit}' "$2"; }
# num_cmp A B SECTION NCOL: every number of the first NCOL columns of
# SECTION in A and B within |a - b| <= 1e-12 max(|b|, 1)
num_cmp() {
    paste <(section_rows "$3" "$1") <(section_rows "$3" "$2") | awk -v nf="$4" '
        { for (i = 1; i <= nf; i++) { a = $i; b = $(i + nf); s = b < 0 ? -b : b; if (s < 1) s = 1;
              d = a - b; if (d < 0) d = -d; if (d > 1e-12 * s) { bad++ } } n++ }
        END { exit !(n > 0 && bad == 0) }'
}
# cal_agree_check SUMMARY DIR: calibrate's friction-angle counts and mean
# (summary) against seeds.tsv and confined.tsv of DIR (issue 35 item 8: one
# rule): friction_angle_seeds = the seeds.tsv rows with an angle,
# friction_angle_seeds_none = those without, the mean over exactly them,
# and confined.tsv's angle per seed the same as seeds.tsv's
cal_agree_check() {
    awk -F'\t' -v S="$1" 'BEGIN{ while ((getline l < S) > 0) { split(l, a, "\t"); v[a[1]]=a[2] } }
        FNR==1{ for(i=1;i<=NF;i++) c[$i]=i; t++; next }
        t==1{ if ($c["friction_deg"]=="nan") no++; else { w++; m+=$c["friction_deg"]; ang[$c["specimen"]]=$c["friction_deg"] } }
        t==2{ f=$c["friction_deg"]; if ((f=="nan") != !($c["specimen"] in ang) || (f!="nan" && f!=ang[$c["specimen"]])) bad=1 }
        END{ m = w ? m/w : "nan"; d=m-v["friction_angle_deg"]; if (d<0) d=-d
             exit bad || w!=v["friction_angle_seeds"] || no!=v["friction_angle_seeds_none"] || (w && d > 1e-12*(m<0?-m:m)) }' "$2/seeds.tsv" "$2/confined.tsv"
}
# py_serve MODULE...: this test's python scripts run in processes forked
# from one python that has imported MODULE... once (tests/pyserve.py):
# `py SCRIPT ARG...` then is `"$PYTHON" SCRIPT ARG...` (SCRIPT - : the
# script from standard input) with standard input from /dev/null, and
# `py_in FILE SCRIPT ARG...` with it from FILE; the script's standard
# output and error follow when it ends, its exit status is py's.  A start
# of python with numpy and meshio costs ~0.3 s of CPU, the fork ~0.01 s.
# The server ends with the test (lib_exit: its CPU counted in the test's).
py_serve() {
    PY_DIR=$LIB_TMP/py
    mkdir "$PY_DIR"
    mkfifo "$PY_DIR/req" "$PY_DIR/rep"
    "$PYTHON" "$TESTS/pyserve.py" "$PY_DIR/req" "$PY_DIR/rep" "$@" < /dev/null &
    PY_PID=$!
    exec {PY_REQ}> "$PY_DIR/req" {PY_REP}< "$PY_DIR/rep"
}
py_serve_end() { exec {PY_REQ}>&-; wait "$PY_PID"; exec {PY_REP}<&-; rm -rf "$PY_DIR"; PY_PID=; }
py() { py_in /dev/null "$@"; }
py_in() {
    local in=$1 script=$2 path=$2 rc
    shift 2
    if [ "$script" = - ]; then path=$PY_DIR/stdin.py; cat > "$path"; fi
    (IFS=$'\t'; set -- "$PWD" "$in" "$PY_DIR/out" "$PY_DIR/err" "$path" "$script" "$@"; printf '%s\n' "$*") >&"$PY_REQ"
    read -r rc <&"$PY_REP" || rc=125
    cat "$PY_DIR/out"; cat "$PY_DIR/err" >&2
    return "$rc"
}
