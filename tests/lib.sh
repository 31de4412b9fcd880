# SPDX-License-Identifier: GPL-2.0-or-later
# Helpers for shell tests (sourced): ok/not ok lines counted by tests/run.sh.
# $BIN, $FIXTURES, $TESTS, $PYTHON are set by the runner.
set -u
ok()    { echo "ok - $*"; }
notok() { echo "not ok - $*"; }
check() { local what=$1; shift; if "$@"; then ok "$what"; else notok "$what"; fi; }
# expect_fail STATUS SUBSTRING CMD...: CMD exits with STATUS, its stderr
# contains SUBSTRING, and its stdout is empty.
expect_fail() {
    local want=$1 msg=$2; shift 2
    local out err rc
    out=$(mktemp); err=$(mktemp)
    "$@" >"$out" 2>"$err"; rc=$?
    if [ "$rc" -eq "$want" ] && grep -qF -- "$msg" "$err" && [ ! -s "$out" ]; then
        ok "fails ($want, '$msg'): $*"
    else
        notok "expected exit $want with '$msg' and empty stdout: $* -> exit $rc, stderr: $(head -c 300 "$err"), stdout bytes: $(wc -c <"$out")"
    fi
    rm -f "$out" "$err"
}
# close_rel A B TOL: |A-B| <= TOL*|B|
close_rel() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN{d=a-b; if(d<0)d=-d; s=b<0?-b:b; if(s<1e-300)s=1e-300; exit !(d<=t*s)}'; }
# stat_of KEY FILE: value of a --stats line
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
# Flow-balance limit for real (packed and damaged) specimens: 1e-10, the
# target of issue 4, under valgrind too (flow's refinement is plain double
# arithmetic since it refines on the flux residual, docs/MODEL-flow.md).
BALANCE_LIMIT=1e-10
