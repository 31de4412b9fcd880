#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Compare two results trees (e.g. of `make paper SEEDS=1-3` before and after
# a change): every .dem, .tsv and .stats file must be in both and byte-
# identical, except the timing keys of .stats files (seconds, seconds_*,
# t_*), which are left out of the comparison.  Prints one line per file
# that differs or is missing (for a .stats file, its first changed lines)
# and a summary; exits 1 if any.
#   bash pipelines/compare-results.sh BASELINE_DIR RESULTS_DIR
set -o pipefail -eu
[ $# -eq 2 ] && [ -d "$1" ] && [ -d "$2" ] || { echo "usage: $0 DIR_A DIR_B" >&2; exit 2; }
a=$1 b=$2
untimed() { grep -Ev '^(seconds|seconds_[A-Za-z0-9_]*|t_[A-Za-z0-9_]*)'$'\t' "$1" || true; }
list() { (cd "$1" && find . -type f \( -name '*.dem' -o -name '*.tsv' -o -name '*.stats' \) | LC_ALL=C sort); }
n=0 bad=0
while read -r f; do
    n=$((n + 1))
    if [ ! -f "$b/$f" ]; then echo "only in $a: $f"; bad=$((bad + 1)); continue; fi
    case $f in
    *.stats) if ! cmp -s <(untimed "$a/$f") <(untimed "$b/$f"); then
            echo "differs: $f: $(diff <(untimed "$a/$f") <(untimed "$b/$f") | grep '^[<>]' | head -4 | tr '\t\n' ' ;')"
            bad=$((bad + 1))
        fi ;;
    *) cmp -s "$a/$f" "$b/$f" || { echo "differs: $f"; bad=$((bad + 1)); } ;;
    esac
done < <(list "$a")
while read -r f; do
    [ -f "$a/$f" ] || { echo "only in $b: $f"; bad=$((bad + 1)); }
done < <(list "$b")
echo "$n files compared, $bad differ"
[ "$bad" -eq 0 ]
