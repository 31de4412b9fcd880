# SPDX-License-Identifier: GPL-2.0-or-later
# load-step's bond_states section: at the frame of event e every bond
# failed by events 1..e-1 carries its failure state (1 tensile, 2 shear),
# every bond of a grain fractured before e is broken (not intact), and no
# other bond has failed (docs/FORMAT.md, frame semantics).  Checked against
# the events section for the paper's biaxial case and for a uniaxial run
# with grain fractures.
. "$TESTS/lib.sh"
"$BIN/pack" --grains 300 --seed 4 --format binary | "$BIN/cement" > c.dem
for loading in biaxial uniaxial-axial; do
    "$BIN/assemble" --loading $loading --Cg 20 c.dem | "$BIN/load-step" --until-post-peak 0.5 --format text > l.dem
    "$BIN/dem-cat" --section events l.dem > ev.tsv
    "$BIN/dem-cat" --section frames l.dem > fr.tsv
    "$BIN/dem-cat" --section bond_states l.dem > bs.tsv
    "$BIN/dem-cat" --section bonds l.dem > bonds.tsv
    nf=$(tail -n +2 fr.tsv | wc -l); nb=$(tail -n +2 bonds.tsv | wc -l)
    check "$loading: bond_states has frames x bonds rows ($nf x $nb)" test "$(tail -n +2 bs.tsv | wc -l)" -eq $((nf * nb))
    check "$loading: grain fractures occur (so the grain rule is exercised)" awk -F'\t' 'NR>1 && $9==3{f=1} END{exit !f}' ev.tsv
    awk -F'\t' '
        FILENAME ~ /bonds.tsv/ { if (FNR > 1) { a[$1] = $2; b[$1] = $3 } next }
        FILENAME ~ /ev.tsv/    { if (FNR > 1) { ne++; el[ne] = $8; mo[ne] = $9 } next }
        FILENAME ~ /fr.tsv/    { if (FNR > 1) fe[$1] = $2; next }
        FNR == 1 { next }
        {   f = $1; k = $2; s = $3; e = fe[f]
            if (!(f in done)) {             # the states events 1..e-1 imply
                delete want; delete broken
                for (i = 1; i < e; i++) {
                    if (mo[i] == 3) broken[el[i]] = 1
                    else if (!(el[i] in want)) want[el[i]] = mo[i]
                }
                done[f] = 1
            }
            g = (a[k] in broken) || (b[k] >= 0 && (b[k] in broken))
            if (k in want && !g) { if (s != want[k] && !(want[k] == 2 && s == 1)) { bad++; if (bad < 4) print "frame " f " bond " k ": state " s ", expected " want[k] } }
            else if (g) { if (s == 0) { bad++; if (bad < 4) print "frame " f " bond " k " of a fractured grain is intact" } }
            else if (s != 0) { bad++; if (bad < 4) print "frame " f " bond " k ": state " s " but no event failed it" }
            n++
        }
        END { print n " rows checked, " bad + 0 " mismatches"; exit bad > 0 }' bonds.tsv ev.tsv fr.tsv bs.tsv > cmp.txt
    check "$loading: every frame's bond states follow from the events before it ($(tail -1 cmp.txt))" test $? -eq 0
done
