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

# load-step --frame-bonds stiffness: bond_states gains kn, ks, the stiffness
# each bond has in K at the frame's solve.  Checked against the bond law
# written out here (docs/MODEL-mechanics.md; lib/laws/bond.c is not used):
# intact Kn0, Ks0 (assemble's springs); tensile / grain-broken residual x
# Kn0, Ks0; shear-failed Ks0 (1 - r)^n after n shear failures and Kn0 or
# residual Kn0 (its side); not in the system 0.  Exact (tolerance 0): the
# same products in the same order.  Frames from every path that keeps them:
# --frames-at (records of the running peak, post-peak), the peak and the
# last event (snapshots), frame 0.
"$BIN/assemble" --loading biaxial c.dem > a.dem
"$BIN/load-step" --until-post-peak 0.5 --frames-every 0 --frames-at 0.5,post:0.9 --format text a.dem > d.dem
"$BIN/load-step" --until-post-peak 0.5 --frames-every 0 --frames-at 0.5,post:0.9 --frame-bonds stiffness --format text a.dem > s.dem
for sec in events frames displacements; do
    check "--frame-bonds stiffness: section $sec as without it (byte-identical)" \
        cmp -s <("$BIN/dem-cat" --section $sec d.dem) <("$BIN/dem-cat" --section $sec s.dem)
done
check "--frame-bonds stiffness: bond_states' frame, bond, state as without it" \
    cmp -s <("$BIN/dem-cat" --section bond_states d.dem | tr -d '\r') <("$BIN/dem-cat" --section bond_states s.dem | cut -f1-3)
check "--frame-bonds stiffness: the columns frame bond state kn ks" \
    test "$("$BIN/dem-cat" --section bond_states s.dem | head -1)" = "$(printf 'frame\tbond\tstate\tkn\tks')"
"$BIN/dem-cat" --format binary s.dem > s.bin
check "--frame-bonds stiffness: text -> binary -> text round trip exact" \
    cmp -s s.dem <("$BIN/dem-cat" --format text s.bin)
"$BIN/load-step" --until-post-peak 0.5 --frames-every 0 --frames-at 0.5,post:0.9 --frame-bonds stiffness --format binary a.dem > s2.bin
check "--frame-bonds stiffness: binary output = text output (history line aside)" \
    cmp -s <("$BIN/dem-cat" --format text s2.bin | grep -v '^history') <(grep -v '^history' s.dem)
cat > law.py <<'PY'
import os, sys
sys.path.insert(0, os.environ["TESTS"])
from text_stream import read, check  # the tests' own reader
path, model = sys.argv[1], sys.argv[2]
head, s = read(path)
sp, B, ev, fr, bs = s["springs"], s["bonds"], s["events"], s["frames"], s["bond_states"]
nb, nf = len(B["id"]), len(fr["frame"])
res = float(head["material_residual"])
check(len(bs["kn"]) == nf * nb and nf >= 4, "%s: %d frames x %d bonds with kn, ks" % (model, nf, nb))
bad, seen = [], {}
for f in range(nf):
    e = fr["event"][f]
    nshear = [0] * nb
    crush = {}
    for x, el, m in zip(ev["event"], ev["element"], ev["mode"]):
        if x < e and m == 2:
            nshear[el] += 1
        if x < e and m == 3:
            crush[el] = crush.get(el, 0) + 1
    for k in range(nb):
        r = f * nb + k
        st, kn, ks = bs["state"][r], bs["kn"][r], bs["ks"][r]
        kn0, ks0 = sp["kn"][k], sp["ks"][k]
        if not sp["active"][k]:
            ok, kind = kn == 0 and ks == 0, "inactive"
        elif st == 0:
            ok, kind = kn == kn0 and ks == ks0, "intact"
        elif st in (1, 3, 4) and model == "paper":
            ok, kind = kn == res * kn0 and ks == res * ks0, "broken"
        elif st == 2:
            want = ks0
            for i in range(max(nshear[k], 1)):
                want = (1 - float(head["material_shear_reduction"])) * want
            ok, kind = ks == want and kn in (kn0, res * kn0), "shear"
            kind += "-closed" if kn == kn0 else "-open"
        elif st == 5 and model == "frictional":
            a, b = B["a"][k], B["b"][k]
            c = 0.5 ** (crush.get(a, 0) + (crush.get(b, 0) if b >= 0 else 0))
            cs = float(head.get("material_contact_stiffness", "1"))
            floor = res * ks0
            if kn == res * kn0:
                ok, kind = ks == floor, "contact-open"
            else:
                stick = max(cs * c * ks0, floor)
                ok = kn == cs * c * kn0 and floor <= ks <= stick
                kind = "contact-stick" if ks == stick else "contact-slip"
        else:
            ok, kind = False, "state %d" % st
        seen[kind] = seen.get(kind, 0) + 1
        if not ok:
            bad.append("frame %d bond %d state %d: kn %r ks %r (kn0 %r ks0 %r)" % (f, k, st, kn, ks, kn0, ks0))
check(not bad, "%s: every bond's kn, ks at every frame as the law gives (%s)%s"
      % (model, ", ".join("%s %d" % kv for kv in sorted(seen.items())), "; " + "; ".join(bad[:3]) if bad else ""))
need = ["intact", "broken", "shear-closed", "shear-open"] if model == "paper" else ["intact", "contact-open", "contact-stick", "contact-slip"]
check(all(seen.get(n, 0) for n in need), "%s: the run has bonds of every kind checked (%s)" % (model, ", ".join(need)))
PY
"$PYTHON" law.py s.dem paper
# the frictional model: a contact's kn is contact_stiffness x c Kn0 closed
# (c = 0.5^crushes of its grains), residual Kn0 open; its ks the slip loop's
# secant between the residual floor and the sticking c Ks0
"$BIN/assemble" --loading biaxial --model frictional c.dem > af.dem
"$BIN/load-step" --events 60 --frame-bonds stiffness --format text af.dem > sf.dem 2>/dev/null
"$PYTHON" law.py sf.dem frictional
expect_fail 2 "bad value for --frame-bonds: 'kn' is not one of state|stiffness" "$BIN/load-step" --frame-bonds kn a.dem
