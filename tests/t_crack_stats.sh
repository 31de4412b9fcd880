# SPDX-License-Identifier: GPL-2.0-or-later
# crack-stats on hand-made event streams whose answers are known
# (fixtures/cracks_small.dem, worked out in docs/MODEL-cracks.md), on
# generated streams with a shear band at a known angle, pass-through, and
# one check per malformed input (exit 1, message with file:line, no stdout).
. "$TESTS/lib.sh"
CS="$BIN/crack-stats"
F="$FIXTURES/cracks_small.dem"
cp "$F" small.dem
col() { # col FILE COLUMN ROW-KEY-COLUMN KEY: value of COLUMN in the row whose KEY-COLUMN == KEY
    awk -F'\t' -v c="$2" -v kc="$3" -v k="$4" 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next} $h[kc]==k{print $h[c]; exit}' "$1"
}

# ---- counts, onset, fabric on the small fixture
"$CS" --out t --stats --strain-bin 0.001 --specimen-at 0,4,peak,last,pre:0.75,post:0.8 small.dem >out.txt 2>st.txt
check "exit 0, nothing on stdout without --pass" test $? -eq 0 -a ! -s out.txt
check "6 cracks: 3 tensile, 2 shear, 1 grain" test "$(stat_of cracks st.txt) $(stat_of tensile st.txt) $(stat_of shear st.txt) $(stat_of grain st.txt)" = "6 3 2 1"
check "peak load factor 10 at event 3" test "$(stat_of peak_load_factor st.txt) $(stat_of peak_event st.txt)" = "10 3"
check "onset_first_crack = 6/10" close_rel "$(stat_of onset_first_crack st.txt)" 0.6 1e-12
# secant stiffness 6/0.0011 = 5454.5; event 2: 8/0.0015 = 5333.3 = 0.978 of it (< 0.98)
check "onset_nonlinear = 8/10 at event 2 (tol 0.02)" test "$(stat_of onset_nonlinear st.txt) $(stat_of onset_nonlinear_event st.txt)" = "0.8 2"
"$CS" --stats --nonlinear-tol 0.05 small.dem 2>st5.txt
check "onset_nonlinear = 10/10 at event 3 (tol 0.05: event 3 at 0.873)" test "$(stat_of onset_nonlinear st5.txt) $(stat_of onset_nonlinear_event st5.txt)" = "1 3"
check "summary.tsv holds the same numbers as --stats" test "$(col t/summary.tsv value key onset_nonlinear) $(col t/summary.tsv value key dominant_crack_angle)" = "$(stat_of onset_nonlinear st.txt) $(stat_of dominant_crack_angle st.txt)"

# Fig. 9b counts per 0.001 strain interval: [0.001,0.002) 2 tensile; [0.002,0.003) shear+grain; [0.003,0.004) tensile+shear
check "counts.tsv: 4 intervals" test "$(awk 'END{print NR-1}' t/counts.tsv)" = 4
check "counts.tsv: tensile/shear/grain per interval" test "$(awk -F'\t' 'NR>1{printf "%s%s%s%s ", $5,$6,$7,$8}' t/counts.tsv)" = "0000 2002 0112 1102 "
check "counts.tsv: cumulative ends at 6" test "$(awk -F'\t' 'END{print $9}' t/counts.tsv)" = 6

# rose: crack angles 90 90 135 80 0 0; interfaces (grain-grain bonds) 90 90 0 0 135
check "rose.tsv: 18 bins of 10 degrees" test "$(awk 'END{print NR-1}' t/rose.tsv)" = 18
check "rose.tsv: crack counts per bin" test "$(awk -F'\t' 'NR>1 && $5>0{printf "%s:%s ", $2, $5}' t/rose.tsv)" = "0:2 80:1 90:2 130:1 "
check "rose.tsv: interface counts per bin (wall bonds left out)" test "$(awk -F'\t' 'NR>1 && $14>0{printf "%s:%s ", $2, $14}' t/rose.tsv)" = "0:2 90:2 130:1 "
check "rose.tsv: error sqrt(n) and fraction n/N" test "$(col t/rose.tsv cracks_err bin 9) $(col t/rose.tsv cracks_frac bin 9)" = "1.41421356 0.333333333"
check "rose.tsv: pre-peak / post-peak split" test "$(awk -F'\t' 'NR>1{p+=$12; q+=$13} END{print p, q}' t/rose.tsv)" = "3 3"
"$CS" --out t20 --angle-bin 20 small.dem
check "--angle-bin 20: 9 bins, counts 2 0 0 0 3 0 1 0 0" test "$(awk -F'\t' 'NR>1{printf "%s ", $5}' t20/rose.tsv)" = "2 0 0 0 3 0 1 0 0 "
# fabric tensor, worked out independently from the angles
read -r want_dom want_ratio want_a < <(awk -F'\t' '/^section events/{s=1; getline; getline; next} /^section/{s=0} s&&NF==12{a=$12*atan2(0,-1)/180; xx+=cos(a)^2; yy+=sin(a)^2; xy+=cos(a)*sin(a); n++}
  END{xx/=n; yy/=n; xy/=n; m=(xx+yy)/2; r=sqrt(((xx-yy)/2)^2+xy^2); d=0.5*atan2(2*xy,xx-yy)*180/atan2(0,-1); if(d<0)d+=180; printf "%.12g %.12g %.12g\n", d, (m+r)/(m-r), 2*r}' small.dem)
check "dominant crack angle $want_dom" close_rel "$(stat_of dominant_crack_angle st.txt)" "$want_dom" 1e-8
check "crack anisotropy (eigenvalue ratio) $want_ratio" close_rel "$(stat_of crack_anisotropy st.txt)" "$want_ratio" 1e-8
check "crack fabric a = lambda_max - lambda_min = $want_a" close_rel "$(stat_of crack_fabric_a st.txt)" "$want_a" 1e-8
check "interfaces: N = [[.5 -.1][-.1 .5]]: ratio 1.5, dominant 135" test "$(stat_of interface_anisotropy st.txt) $(stat_of dominant_interface_angle st.txt) $(stat_of interfaces st.txt)" = "1.5 135 5"
check "fabric.tsv: tensile planes 90 90 0: ratio 2, dominant 90" test "$(col t/fabric.tsv eigen_ratio set tensile) $(col t/fabric.tsv dominant_angle set tensile)" = "2 90"
check "fabric.tsv: one grain crack: ratio undefined (empty), dominant 80" test "$(col t/fabric.tsv eigen_ratio set grain)|$(col t/fabric.tsv dominant_angle set grain)" = "|80"

# curve and permeability: frames at events 0, 2, 4, 6; k carried from the last frame
check "curve.tsv: event 0 plus 6 events" test "$(awk 'END{print NR-1}' t/curve.tsv)" = 7
check "curve.tsv: load_rel per event" test "$(awk -F'\t' 'NR>1{printf "%s ", $3}' t/curve.tsv)" = "0 0.6 0.8 1 0.9 0.7 0.5 "
check "curve.tsv: kyy_rel carried from the last frame" test "$(awk -F'\t' 'NR>1{printf "%s/%s ", $9, $11}' t/curve.tsv)" = "1/0 1/0 0.9/1 0.9/1 0.95/2 0.95/2 1.3/3 "
check "curve.tsv: mode words and cumulative count" test "$(awk -F'\t' 'NR>1{printf "%s%s ", $12, $13}' t/curve.tsv)" = "none0 tensile1 tensile2 shear3 grain4 tensile5 shear6 "
check "perm.tsv: 4 frames, post-peak after event 3" test "$(awk -F'\t' 'NR>1{printf "%s:%s:%s ", $2, $4, $10}' t/perm.tsv)" = "0:0:0 2:0.8:0 4:0.9:1 6:0.5:1 "

# specimen tables
check "specimen_index: pre:0.75 is event 2, post:0.8 is event 5, peak 3, last 6" test "$(awk -F'\t' 'NR>1{printf "%s=%s ", $1, $2}' t/specimen_index.tsv)" = "0=0 4=4 peak=3 last=6 pre:0.75=2 post:0.8=5 "
check "cracks_at_4: 4 cracks, the grain crack 1.8 mm long" test "$(awk 'END{print NR-1}' t/cracks_at_4.tsv) $(col t/cracks_at_4.tsv length event 4)" = "4 1.8"
check "grains_at_4: grain 0 broken, displacements of frame 2" test "$(col t/grains_at_4.tsv broken id 0)$(col t/grains_at_4.tsv broken id 1) $(col t/grains_at_4.tsv uy id 3)" = "10 -0.004"
check "grains_at_0: undeformed, nothing broken" test "$(awk -F'\t' 'NR>1{s+=$5^2+$6^2+$8} END{print s}' t/grains_at_0.tsv)" = 0
check "bonds.tsv: bond 2 broken by the grain fracture (event 4)" test "$(col t/bonds.tsv failed_event id 2) $(col t/bonds.tsv failed_mode id 2)" = "4 grain"
check "bonds.tsv: wall bond to the top ends on the wall" test "$(col t/bonds.tsv dy id 6)" = 1
check "conduits.tsv: conductance pi r^4 / (8 l) (Eq. 4, mu = 1: the flow's and the ParaView export's)" close_rel "$(col t/conduits.tsv conductance id 1)" "$(awk 'BEGIN{printf "%.12g", atan2(0, -1) * 0.04^4 / (8 * 0.35)}')" 1e-8
check "conduits.tsv: boundary conduit to the bottom ends at y = 0" test "$(awk -F'\t' '$1==1{print $7+$9}' t/conduits.tsv)" = 0
check "density.tsv: 10 x 10 cells hold the 6 cracks" test "$(awk -F'\t' 'NR>1{n++; s+=$9} END{print n, s}' t/density.tsv)" = "100 6"

# ---- pass-through and stdin
"$CS" --pass < small.dem > pass.dem
check "--pass: the stream plus one history line" test "$(grep -v '^history' pass.dem | cmp - small.dem && grep -c '^history crack-stats' pass.dem)" = 1
cat small.dem | "$CS" --out piped >/dev/null
check "stdin in a pipe: same tables as from a file" cmp -s piped/rose.tsv t/rose.tsv
"$CS" --out t2 --strain-bin 0.001 --specimen-at 0,4,peak,last,pre:0.75,post:0.8 small.dem
check "deterministic: the same tables twice" diff -r -q t t2

# ---- a shear band at a known angle: uniform cracks before the peak,
# then 250 cracks in a 1 mm band through the centre plus 100 uniform ones
gen_band() { # gen_band ANGLE_TO_VERTICAL SEED
    awk -v tv="$1" -v seed="$2" 'BEGIN{
      srand(seed); pi=atan2(0,-1); W=10; H=20; nx=20; ny=40
      printf "DEMSTREAM 1 text\nbox_width %d\nbox_height %d\nend_header\n", W, H
      printf "section grains %d\nid\tx\ty\tr\ni\tf\tf\tf\n", nx*ny
      for(j=0;j<ny;j++) for(i=0;i<nx;i++) printf "%d\t%.4f\t%.4f\t0.24\n", j*nx+i, 0.25+0.5*i, 0.25+0.5*j
      nb=(nx-1)*ny+nx*(ny-1); printf "section bonds %d\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n", nb
      k=0; for(j=0;j<ny;j++) for(i=0;i<nx;i++){ g=j*nx+i
        if(i+1<nx) printf "%d\t%d\t%d\t0.2\t0.02\t0.02\n", k++, g, g+1
        if(j+1<ny) printf "%d\t%d\t%d\t0.2\t0.02\t0.02\n", k++, g, g+nx }
      npre=300; nband=250; nbg=100; n=npre+nband+nbg
      printf "section events %d\nevent\tload_factor\taxial_stress\tlateral_stress\taxial_strain\tlateral_strain\tvolumetric_strain\telement\tmode\tx\ty\tangle\n", n
      printf "i\tf\tf\tf\tf\tf\tf\ti\ti\tf\tf\tf\n"
      phi=(90-tv)*pi/180; ux=cos(phi); uy=sin(phi)
      for(e=1;e<=n;e++){
        if(e<=npre){ lf=5+5*e/npre; x=W*rand(); y=H*rand() }
        else { lf=10-4*(e-npre)/(n-npre)
          if(e<=npre+nband){ do { t=(rand()-0.5)*2*sqrt(W*W+H*H); s=rand()-0.5; x=W/2+t*ux-s*uy; y=H/2+t*uy+s*ux } while(x<0||x>W||y<0||y>H) }
          else { x=W*rand(); y=H*rand() } }
        printf "%d\t%.6f\t%.6f\t%.6f\t%.8f\t0\t0\t%d\t%d\t%.5f\t%.5f\t%.3f\n", e, lf, lf, lf/4, 0.001*e/n+0.0005, (e*7)%nb, 1+e%2, x, y, 180*rand()
      }
      print "end_stream" }'
}
for tv in 30 60 -30; do
    gen_band "$tv" 7 > band.dem
    "$CS" --stats --band-width 1.5 band.dem 2>bst.txt
    want=${tv#-}
    check "band at $tv deg to the vertical: band_angle $(stat_of band_angle bst.txt) within 3 deg of $want" \
        awk -v a="$(stat_of band_angle bst.txt)" -v w="$want" 'BEGIN{d=a-w; exit !(d<3 && d>-3)}'
    check "band at $tv deg: direction $(stat_of band_direction bst.txt) within 3 deg of $((90 - tv))" \
        awk -v a="$(stat_of band_direction bst.txt)" -v w="$((90 - tv))" 'BEGIN{d=a-w; if(d>90)d-=180; if(d<-90)d+=180; exit !(d<3 && d>-3)}'
    check "band at $tv deg: searched in the 350 post-peak cracks, localization $(stat_of localization bst.txt) > 0.4" \
        awk -v n="$(stat_of band_cracks bst.txt)" -v l="$(stat_of localization bst.txt)" 'BEGIN{exit !(n==350 && l>0.4)}'
done
"$CS" --stats --band-width 1.5 --band-from all band.dem 2>ball.txt
check "--band-from all: 650 cracks, weaker localization ($(stat_of localization ball.txt))" \
    awk -v n="$(stat_of band_cracks ball.txt)" -v l="$(stat_of localization ball.txt)" -v p="$(stat_of localization bst.txt)" 'BEGIN{exit !(n==650 && l<p)}'
check "load axis y (axial stress 4x lateral)" test "$(stat_of load_axis bst.txt)" = y
check "density Gini of the band stream > 0.3 ($(stat_of density_gini bst.txt))" awk -v g="$(stat_of density_gini bst.txt)" 'BEGIN{exit !(g>0.3)}'

# ---- usage errors (exit 2)
expect_fail 2 "nothing to do" "$CS" small.dem
expect_fail 2 "does not divide 180" "$CS" --stats --angle-bin 7 small.dem
expect_fail 2 "event 99 is not in the events section" "$CS" --out u --specimen-at 99 small.dem
expect_fail 2 "'soon' is not an event number" "$CS" --out u --specimen-at 3,soon small.dem
expect_fail 2 "no post-peak event with load <= 0.1" "$CS" --out u --specimen-at post:0.1 small.dem
expect_fail 2 "unknown option '--bins'" "$CS" --bins 3 small.dem

# ---- malformed input: one file per case (events rows are lines 26-31)
bad() { # bad NAME MESSAGE  (content on stdin)
    cat > "$1.dem"
    expect_fail 1 "$2" "$CS" --out o --pass "$1.dem"
    check "$1: no tables written" test ! -e o/curve.tsv
}
ev() { awk -F'\t' -v OFS='\t' -v line="$1" -v c="$2" -v v="$3" 'NR==line{$c=v} {print}' small.dem; }
ev 28 9 9 | bad mode "mode.dem:28: unknown failure mode 9 (1 tensile, 2 shear, 3 grain, 4 stability, 5 contact, 6 instability)"
ev 28 9 4 | bad stability_grain "stability_grain.dem:28: stability event at grain 4, but grains are -1..3"
ev 28 9 0 | bad mode0 "mode0.dem:28: unknown failure mode 0"
ev 29 1 2 | bad order "order.dem:29: event numbers must increase: 2 after 3"
ev 26 1 0 | bad event0 "event0.dem:26: event number 0 (events count from 1)"
ev 27 8 7 | bad bond_range "bond_range.dem:27: tensile failure of bond 7, but bonds are 0..6"
ev 29 8 4 | bad grain_range "grain_range.dem:29: grain fracture of grain 4, but grains are 0..3"
ev 27 8 -1 | bad bond_negative "bond_negative.dem:27: tensile failure of bond -1"
ev 27 12 180 | bad angle "angle.dem:27: crack angle 180 outside [0, 180) degrees"
ev 27 12 -5 | bad angle_neg "angle_neg.dem:27: crack angle -5 outside [0, 180)"
ev 27 2 -1 | bad load "load.dem:27: negative load factor -1"
sed 's/^event\tload_factor/event\tload/' small.dem | bad column "column.dem: section 'events' has no column 'load_factor'"
sed 's/^section events/section evnts/' small.dem | bad no_events "no_events.dem: missing section 'events'"
# issue 35 item 10: a stream straight from assemble says what to do
"$BIN/pack" --grains 60 --seed 3 | "$BIN/cement" | "$BIN/assemble" >unloaded.dem
expect_fail 1 "crack-stats: unloaded.dem: missing section 'events': no loading run in this stream; run load-step on it first" "$CS" --out u --pass unloaded.dem
check "unloaded: no tables written" test ! -e u/curve.tsv
(set -o pipefail; "$BIN/pack" --grains 60 --seed 3 | "$BIN/cement" | "$BIN/assemble" | "$CS" --stats >pipe.out 2>pipe.err); rc=$?
check "pack | cement | assemble | crack-stats --stats: exit $rc (1), 'run load-step on it first', empty stdout" \
    sh -c "[ $rc -eq 1 ] && grep -q 'crack-stats: stdin: missing section .events.: .*run load-step on it first' pipe.err && [ ! -s pipe.out ]"
awk -F'\t' -v OFS='\t' '/^section frames/{s=NR} s && NR==s+4{$2=9} {print}' small.dem | bad frame_event "frame_event.dem:36: frame 1 names event 9, which is not in the events section"
awk -F'\t' -v OFS='\t' '/^section frames/{s=NR} s && NR==s+5{$2=1} {print}' small.dem | bad frame_order "frame_order.dem:37: frame events must not decrease: 1 after 2"
awk -F'\t' -v OFS='\t' '/^section permeability/{s=NR} s && NR==s+4{$1=7} {print}' small.dem | bad perm_frame "perm_frame.dem:62: permeability of frame 7, which is not in the frames section"
awk -F'\t' -v OFS='\t' '/^section permeability/{s=NR} s && NR==s+4{$1=0} {print}' small.dem | bad perm_dup "perm_dup.dem:62: second permeability row for frame 0"
awk -F'\t' -v OFS='\t' '/^section displacements/{s=NR} s && NR==s+4{$2=4} {print}' small.dem | bad disp_grain "disp_grain.dem:43: displacement of grain 4, but grains are 0..3"
awk -F'\t' -v OFS='\t' '/^section conduits/{s=NR} s && NR==s+4{$4=-7} {print}' small.dem | bad conduit "neither a pore nor a wall code"
sed '/^section bonds/,/^section events/{s/^4\t0\t3/4\t0\t9/}' small.dem | bad bond_grain "bond_grain.dem:20:"

# ---- timing on a larger stream (recorded, loose bound)
gen_band 30 3 > band.dem
"$CS" --stats --out big band.dem 2>big.txt
check "650-event stream analysed in $(stat_of seconds big.txt) s (< 5 s)" awk -v s="$(stat_of seconds big.txt)" 'BEGIN{exit !(s<5)}'

# ---- issue 18 item 6: a run that fails, stdout's close included, leaves no
# table in --out looking complete (tables are renamed only after the close)
"$CS" --pass --out full small.dem >/dev/full 2>full.err; rc=$?
check "--pass --out d > /dev/full: exit 1 and the message (exit $rc)" \
    sh -c "test $rc -eq 1 && grep -q 'error writing standard output: No space left on device' full.err"
check "--pass --out d > /dev/full: no table in d (not even curve.tsv), no .tmp" \
    test -z "$(ls full 2>/dev/null)"
"$CS" --pass --out closed small.dem >&- 2>closed.err; rc=$?
check "--pass --out d with stdout closed: exit 1, no table, no .tmp (exit $rc)" \
    sh -c "test $rc -eq 1 && test -z \"\$(ls closed 2>/dev/null)\""
"$CS" --pass --out fine small.dem >fine.dem
"$CS" --out nopass small.dem
check "--pass --out d that succeeds: the 12 tables of a run without --pass, no .tmp" \
    sh -c 'test "$(ls fine | grep -c "\.tsv$")" -eq 12 && diff -r -q fine nopass'

# ---- issue 18 item 8: --grid bounded by the specimen (max(10^4, 4 N) cells),
# temporaries removed on a signal
expect_fail 2 "--grid 3000 gives 9000000 density cells (3000 x 3000); at most max(10000, 4 per grain) = 10000 for this specimen of 4 grains" \
    "$CS" --grid 3000 --out g3000 small.dem
check "--grid 3000 refused: no folder made" test ! -e g3000
expect_fail 2 "use --grid 100 or less" "$CS" --grid 101 --stats small.dem
"$CS" --grid 100 --out g100 small.dem
check "--grid 100 on 4 grains (10^4 cells, the floor) is allowed: 10000 cells" \
    test "$(awk 'END{print NR-1}' g100/density.tsv)" = 10000
# a specimen of 3000 grains: the per-grain part rules (12000 cells, 77 x 154)
"$BIN/pack" --grains 3000 --seed 3 | "$BIN/cement" | "$BIN/assemble" | "$BIN/load-step" --events 2 >g3k.dem
"$CS" --grid 77 --out g77 g3k.dem
check "3000 grains: --grid 77 (11858 cells <= 4 x 3000) allowed" test "$(awk 'END{print NR-1}' g77/density.tsv)" = 11858
expect_fail 2 "--grid 78 gives 12168 density cells (78 x 156); at most max(10000, 4 per grain) = 12000 for this specimen of 3000 grains" \
    "$CS" --grid 78 --out g78 g3k.dem
# SIGINT while the 5th table is being written (test hook): no .tmp, no table
DEM_TEST_SIGNAL_AFTER_TMP=5 "$CS" --out sig --pass small.dem >sig.dem 2>sig.err; rc=$?
check "SIGINT while writing tables: killed by the signal (exit $rc = 130)" test "$rc" -eq 130
check "SIGINT while writing tables: no .tmp and no table left in --out" test -z "$(ls sig 2>/dev/null)"
check "SIGINT while writing tables: stdout empty" test ! -s sig.dem
# two --specimen-at entries naming one event write one table twice: renamed once
"$CS" --out twice --specimen-at peak,3,last,6 small.dem 2>twice.err; rc=$?
check "--specimen-at peak,3: the same event twice, exit $rc, one grains_at_3.tsv, no .tmp ($(head -c 100 twice.err))" \
    sh -c "test $rc -eq 0 -a -s twice/grains_at_3.tsv -a -z \"\$(ls twice | grep '\.tmp\$')\" -a ! -s twice.err"

# a real SIGTERM while --pass blocks on a full pipe (the tables are written,
# not yet renamed): none left, no .tmp (a background job ignores SIGINT, so
# TERM stands for both here; the handler is the same)
rm -f blk.fifo; mkfifo blk.fifo
"$CS" --pass --out blk g3k.dem >blk.fifo 2>blk.err &
pid=$!
exec 3<blk.fifo
# the state the test is about: every table written (curve.tsv, the last,
# under its .tmp name) and the tool blocked writing the stream into the pipe
blocked() { [ -e blk/curve.tsv.tmp ] && grep -q pipe_write "/proc/$pid/wchan" 2>/dev/null; }
for i in $(seq 500); do blocked && break; sleep 0.02; done
kill -TERM "$pid"; wait "$pid"; rc=$?
exec 3<&-
check "SIGTERM while --pass blocks: killed by the signal (exit $rc = 143)" test "$rc" -eq 143
check "SIGTERM while --pass blocks: no table and no .tmp left in --out ($(ls blk 2>/dev/null | head -3 | tr '\n' ' '))" \
    test -z "$(ls blk 2>/dev/null)"
