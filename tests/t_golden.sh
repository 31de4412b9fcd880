# SPDX-License-Identifier: GPL-2.0-or-later
# Golden outputs of load-step, flow and crack-stats (netpbm's .ok files):
# the chain assemble | load-step | flow | crack-stats on the golden cemented
# specimen fixtures/cement_small.dem, its tables compared with
# tests/golden/*.ok number by number within 1e-12 max(|golden|, 1), text
# fields exactly.  After a change that is meant to move these numbers,
# write the new .ok files with
#   GOLDEN_WRITE=tests/golden make test T=t_golden
# and say why in the commit.
. "$TESTS/lib.sh"
G=$TESTS/golden
"$BIN/assemble" "$FIXTURES/cement_small.dem" > assembled.dem
"$BIN/load-step" --until-post-peak 0.5 --frames-every 0 assembled.dem > loaded.dem
check "load-step on cement_small: exit 0" test $? -eq 0
"$BIN/flow" loaded.dem > flowed.dem
check "flow on it: exit 0" test $? -eq 0
mkdir cs && "$BIN/crack-stats" --out cs flowed.dem
check "crack-stats on it: exit 0" test $? -eq 0
for s in events frames displacements; do
    "$BIN/dem-cat" --section "$s" loaded.dem > "load-step-$s.tsv"
done
"$BIN/dem-cat" --section permeability flowed.dem > flow-permeability.tsv
cp cs/curve.tsv crack-stats-curve.tsv
cp cs/counts.tsv crack-stats-counts.tsv
cp cs/summary.tsv crack-stats-summary.tsv
outputs="load-step-events load-step-frames load-step-displacements flow-permeability
         crack-stats-curve crack-stats-counts crack-stats-summary"
if [ -n "${GOLDEN_WRITE:-}" ]; then
    for f in $outputs; do cp "$f.tsv" "$ROOT/$GOLDEN_WRITE/$f.ok"; done
fi
# golden_cmp OUT OK: the same lines and fields; numbers within 1e-12 max(|b|, 1)
golden_cmp() {
    awk -F'\t' 'NR == FNR { ok[FNR] = $0; n = FNR; next }
        { m = FNR; split(ok[FNR], b, "\t")
          if (NF != length(b)) { printf "line %d: %d fields, golden %d\n", FNR, NF, length(b); bad = 1; exit }
          for (i = 1; i <= NF; i++) {
              num = "^[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?$"
              if ($i ~ num && b[i] ~ num) {
                  d = $i - b[i]; if (d < 0) d = -d; s = b[i] < 0 ? -b[i] : b[i]; if (s < 1) s = 1
                  if (d > 1e-12 * s) { printf "line %d field %d: %s, golden %s\n", FNR, i, $i, b[i]; bad = 1; exit }
              } else if ($i != b[i]) { printf "line %d field %d: %s, golden %s\n", FNR, i, $i, b[i]; bad = 1; exit }
          } }
        END { if (!bad && m != n) { printf "%d lines, golden %d\n", m, n; bad = 1 } exit bad }' "$2" "$1"
}
for f in $outputs; do
    why=$(golden_cmp "$f.tsv" "$G/$f.ok")
    check "golden $f: every number within 1e-12 of tests/golden/$f.ok ${why:+($why)}" test -z "$why"
done
# the comparison itself fails on a changed number, a changed word, a lost line
awk -F'\t' 'BEGIN { OFS = "\t" } NR == 3 { $2 = $2 * (1 + 1e-9) } 1' load-step-events.tsv > bumped.tsv
check "golden_cmp rejects a number off by 1e-9" test -n "$(golden_cmp bumped.tsv "$G/load-step-events.ok")"
sed '$d' flow-permeability.tsv > cut.tsv
check "golden_cmp rejects a lost line" test -n "$(golden_cmp cut.tsv "$G/flow-permeability.ok")"
sed '3s/shear/tensile/' crack-stats-curve.tsv > word.tsv
check "golden_cmp rejects a changed word" test -n "$(golden_cmp word.tsv "$G/crack-stats-curve.ok")"
