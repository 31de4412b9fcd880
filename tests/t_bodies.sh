# SPDX-License-Identifier: GPL-2.0-or-later
# Every grain is a body on the updated geometry (docs/MODEL-large.md, "Every
# grain is a body"; issue 33 item 2): a ring of eight bonded grains between
# the platens holds a rattler (skeleton status 1) in its middle, 0.065 mm
# from its four neighbours; driven by displacement, its first four events
# (at 1.4 % strain) close the ring on it (the run stops there: the ring's
# own collapse at 5.7 %, 74 MPa on its three grains' width, presses its
# bonded grains 0.10 r into each other and the platen, the elastic overlap
# of a contact whose stiffness is the bond's Kn0, as the paper's; the
# platen case below runs through a collapse):
# - the rattler has dofs of its own (free_grains 1) and moves;
# - it joins the skeleton and carries load: at some frame it is pressed by
#   the grain above and the grain below at once (both overlaps > 1e-3 r);
# - no pair of grains, from the frames' positions (pipelines/check-overlaps.py,
#   independent of the run), ever overlaps by 0.05 of the smaller radius;
# - equilibrium at every recorded state: the largest mean unbalanced-force
#   ratio at a restoration's end is within --solver-unbalanced (1e-5);
# - the rerun gives the same bytes.
# And the new knobs' bad values exit 2 with a message and empty stdout.
. "$TESTS/lib.sh"

cat >g.tsv <<'EOF'
# x y radius: a ring of eight grains (bonded by cement --ratio 0.01), a rattler in the middle
0.5 0.5 0.495
1.5 0.5 0.495
2.5 0.5 0.495
0.5 1.5 0.495
1.5 1.5 0.44
2.5 1.5 0.495
0.5 2.5 0.495
1.5 2.5 0.495
2.5 2.5 0.495
EOF
"$BIN/pack" --from g.tsv --width 3 --height 3 | "$BIN/cement" --ratio 0.01 |
    "$BIN/assemble" --loading uniaxial-axial >a.dem
check "the middle grain is a rattler of the assembled stream" \
    test "$(section_rows skeleton a.dem | awk '$1 == 4 { print $3 }')" = 1

run() { "$BIN/load-step" --geometry updated --control displacement --events 4 \
    --frames-every 1 "$@" a.dem; }
run --stats=r.stats >r.dem 2>r.err
rc=$?
check "the run ends at its 4 events (exit $rc, stop $(stat_of stop r.stats))" \
    test "$rc" = 0 -a "$(stat_of stop r.stats)" = events
check "the rattler is a body: free_grains 1" test "$(stat_of free_grains r.stats)" = 1
# overlaps of the rattler (grain 4) with the grain below (1) and above (7), per frame
"$PYTHON" - "$BIN/dem-cat" a.dem r.dem >rat.txt <<'EOF'
import subprocess, sys
dc, a, r = sys.argv[1:4]
def rows(p, s):
    out = subprocess.run([dc, "--section", s, p], capture_output=True, text=True, check=True)
    return [l.split("\t") for l in out.stdout.splitlines()[1:] if l]
g = {int(x[0]): tuple(map(float, x[1:4])) for x in rows(a, "grains")}
pos = {}
for f, i, ux, uy, _ in rows(r, "displacements"):
    pos.setdefault(int(f), {})[int(i)] = (g[int(i)][0] + float(ux), g[int(i)][1] + float(uy))
for f in sorted(pos):
    p = pos[f]
    ov = lambda j: (g[4][2] + g[j][2] - ((p[4][0] - p[j][0]) ** 2 + (p[4][1] - p[j][1]) ** 2) ** 0.5) / g[4][2]
    print(f, "%.17g %.17g %.17g" % (ov(1), ov(7), ((p[4][0] - g[4][0]) ** 2 + (p[4][1] - g[4][1]) ** 2) ** 0.5))
EOF
check "the rattler moves ($(tail -1 rat.txt | cut -d' ' -f4) mm)" \
    awk '{ if ($4 > m) m = $4 } END { exit !(m > 0.01) }' rat.txt
check "the rattler joins the skeleton and carries load: pressed from below and above at once" \
    awk '{ if ($2 > 1e-3 && $3 > 1e-3) n++ } END { exit !(n > 0) }' rat.txt
"$PYTHON" "$ROOT/pipelines/check-overlaps.py" "$BIN/dem-cat" a.dem r.dem 0.05 >ovl.txt
orc=$?
check "no pair overlaps by 0.05 of the smaller radius, no grain a platen, at any frame ($(tail -1 ovl.txt | cut -f2,9))" \
    test "$orc" = 0
# (the frames' value is printed to 6 digits)
check "the run's own max_overlap_ratio covers every pair (>= the frames' largest)" \
    awk -v s="$(stat_of max_overlap_ratio r.stats)" -v f="$(tail -1 ovl.txt | cut -f2)" \
        'BEGIN { exit !(s >= f * (1 - 1e-5) - 1e-12) }'
check "equilibrium at every restoration: mean unbalanced-force ratio <= 1e-5 ($(stat_of max_unbalanced_ratio r.stats))" \
    awk -v u="$(stat_of max_unbalanced_ratio r.stats)" 'BEGIN { exit !(u <= 1e-5) }'
cp r.stats r1.stats; run --stats=r.stats >r2.dem 2>/dev/null
check "the rerun gives the same bytes" cmp -s r.dem r2.dem

# A free grain at a platen: five columns of three bonded grains, the bottom
# grain of the middle column a rattler 0.06 mm above the bottom platen and
# 0.065 mm below the grain over it.  Driven to 12 % strain (past the
# specimen's collapse) the grain above pushes it onto the platen: a platen
# contact forms for it (before, it passed through the platen: 0.21 mm,
# 0.47 r, below it at the end), it is pressed by the platen and the grain
# above at once, and no grain, from the frames, enters a platen or another
# grain by 0.05 r.
cat >g2.tsv <<'EOF'
# x y radius: five columns of three bonded grains, the bottom one of the middle column a rattler
0.5 0.5 0.495
1.5 0.5 0.495
2.5 0.5 0.44
3.5 0.5 0.495
4.5 0.5 0.495
0.5 1.5 0.495
1.5 1.5 0.495
2.5 1.5 0.495
3.5 1.5 0.495
4.5 1.5 0.495
0.5 2.5 0.495
1.5 2.5 0.495
2.5 2.5 0.495
3.5 2.5 0.495
4.5 2.5 0.495
EOF
"$BIN/pack" --from g2.tsv --width 5 --height 3 | "$BIN/cement" --ratio 0.01 |
    "$BIN/assemble" --loading uniaxial-axial >p.dem
check "the bottom middle grain is a rattler of the assembled stream" \
    test "$(section_rows skeleton p.dem | awk '$1 == 2 { print $3 }')" = 1
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.12 --frames-every 1 \
    --stats=p.stats p.dem >pr.dem 2>pr.err
rc=$?
check "the platen run reaches 12 % strain (exit $rc, stop $(stat_of stop p.stats))" \
    test "$rc" = 0 -a "$(stat_of stop p.stats)" = strain
check "a contact formed in the run (the rattler's with the platen: $(stat_of contacts_formed p.stats))" \
    test "$(stat_of contacts_formed p.stats)" -ge 1
# per frame: the rattler's gap to the bottom platen over its radius, its overlap with grain 7 above
"$PYTHON" - "$BIN/dem-cat" p.dem pr.dem >prat.txt <<'EOF'
import subprocess, sys
dc, a, r = sys.argv[1:4]
def rows(p, s):
    out = subprocess.run([dc, "--section", s, p], capture_output=True, text=True, check=True)
    return [l.split("\t") for l in out.stdout.splitlines()[1:] if l]
g = {int(x[0]): tuple(map(float, x[1:4])) for x in rows(a, "grains")}
pos = {}
for f, i, ux, uy, _ in rows(r, "displacements"):
    pos.setdefault(int(f), {})[int(i)] = (g[int(i)][0] + float(ux), g[int(i)][1] + float(uy))
for f in sorted(pos):
    p, r2 = pos[f], g[2][2]
    d = ((p[2][0] - p[7][0]) ** 2 + (p[2][1] - p[7][1]) ** 2) ** 0.5
    print(f, "%.17g %.17g" % ((p[2][1] - r2) / r2, (r2 + g[7][2] - d) / r2))
EOF
check "the rattler never passes the platen (lowest gap $(sort -g -k2 prat.txt | head -1 | cut -d' ' -f2) r)" \
    awk '{ if ($2 < -0.05) n++ } END { exit !(NR > 0 && n == 0) }' prat.txt
check "the rattler is pressed by the platen and the grain above at once" \
    awk '{ if ($2 < 0 && $3 > 0) n++ } END { exit !(n > 0) }' prat.txt
"$PYTHON" "$ROOT/pipelines/check-overlaps.py" "$BIN/dem-cat" p.dem pr.dem 0.05 >povl.txt
orc=$?
check "platen run: no pair by 0.05 r, no grain into a platen by 0.05 r ($(tail -1 povl.txt | cut -f2,9))" \
    test "$orc" = 0

# The platen stats count the platen contacts formed in the run: with
# platen friction the same run ends with 9 of the stream's platen springs
# closed (measured) and the rattler's formed contact pressed by the platen,
# so platen_contacts is more than 9 (it read 9 when the stats looked at the
# stream's springs only; 11 with the formed contacts).
"$BIN/pack" --from g2.tsv --width 5 --height 3 | "$BIN/cement" --ratio 0.01 |
    "$BIN/assemble" --loading uniaxial-axial --platen-friction 0.5 >pf.dem
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.12 \
    --stats=pf.stats pf.dem >/dev/null 2>pf.err
# The rolling limit is a law of two grains that meet: the rattler's platen
# contact, formed in the run, rolls freely (its law once read the radius of
# a grain at the wall's code, before the grain array: AddressSanitizer's
# heap underflow in check-asan, valgrind's invalid read).
"$BIN/pack" --from g2.tsv --width 5 --height 3 | "$BIN/cement" --ratio 0.01 |
    "$BIN/assemble" --model frictional --loading uniaxial-axial --rolling-friction 0.1 >pr2.dem
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.12 \
    --stats=pr2.stats pr2.dem >pr2r.dem 2>pr2.err
rc=$?
check "--rolling-friction: the rattler's platen contact forms and the run reaches 12 % (exit $rc, formed $(stat_of contacts_formed pr2.stats))" \
    test "$rc" = 0 -a "$(stat_of contacts_formed pr2.stats)" -ge 1
check "platen friction: the formed platen contacts are in platen_contacts ($(stat_of platen_contacts pf.stats) > 9, formed $(stat_of contacts_formed pf.stats))" \
    test "$(stat_of platen_contacts pf.stats)" -gt 9 -a "$(stat_of contacts_formed pf.stats)" -ge 1

# the knobs of the dynamics
expect_fail 2 "solver-unbalanced" "$BIN/load-step" --geometry updated --solver-unbalanced 0 a.dem
expect_fail 2 "solver-dynamics" "$BIN/load-step" --geometry updated --solver-dynamics 2 a.dem
expect_fail 2 "solver-relax-stall" "$BIN/load-step" --geometry updated --solver-relax-stall 0 a.dem
expect_fail 2 "need --geometry updated" "$BIN/load-step" --solver-dynamics 1 a.dem
