# SPDX-License-Identifier: GPL-2.0-or-later
# load-step: equilibrium and residual at every event (--check), stats
# consistency, update vs --exact over 1000+ events, a specimen mirrored
# about x = y with the loads turned gives the same events, frames, collapse
# with exit 3 after writing every event, bad input and usage errors.
. "$TESTS/lib.sh"
# events section -> TSV "event lambda ... angle" (text streams)
events() { awk '/^section /{f=($2=="events"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f' "$1"; }
rows() { awk -v s="$2" '$1=="section" && $2==s {print $3}' "$1"; }

"$BIN/pack" --seed 1 | "$BIN/cement" | "$BIN/assemble" >asm.dem
"$BIN/load-step" --check --stats --until-post-peak 0.5 asm.dem >run.dem 2>stats.txt
check "paper-size run to 50% post-peak with --check: exit 0" test $? -eq 0 -a -s run.dem
for k in events peak_load_factor peak_event axial_strain_at_peak first_failure_load_fraction \
    tensile shear grain updates refactorizations max_residual rcond rattlers mechanisms \
    status_iterations seconds; do
    check "stats key $k" grep -q "^$k	" stats.txt
done
n=$(stat_of events stats.txt)
check "events ($n) = rows of the events section" test "$n" = "$(rows run.dem events)"
check "tensile + shear + grain = events" test $(($(stat_of tensile stats.txt) + $(stat_of shear stats.txt) + $(stat_of grain stats.txt))) -eq "$n"
imb=$(stat_of max_imbalance stats.txt); res=$(stat_of max_residual stats.txt)
check "equilibrium on every grain and platen at every event ($imb <= 1e-9)" awk -v v="$imb" 'BEGIN{exit !(v <= 1e-9)}'
check "residual at every event ($res <= 1e-10)" awk -v v="$res" 'BEGIN{exit !(v <= 1e-10)}'
events run.dem >ev.tsv
peak=$(awk -F'\t' 'NR==1||$2>m{m=$2} END{printf "%.17g", m}' ev.tsv)
check "peak_load_factor = max load factor" close_rel "$(stat_of peak_load_factor stats.txt)" "$peak" 1e-15
first=$(awk -F'\t' 'NR==1{printf "%.17g", $2}' ev.tsv)
check "first_failure_load_fraction = first / peak" close_rel "$(stat_of first_failure_load_fraction stats.txt)" "$(awk -v a="$first" -v b="$peak" 'BEGIN{printf "%.17g", a/b}')" 1e-12
last=$(awk -F'\t' 'END{printf "%.17g", $2}' ev.tsv)
check "stopped at <= 50% of the peak after it" awk -v l="$last" -v p="$peak" 'BEGIN{exit !(l <= 0.5*p)}'
check "modes are 1, 2, 3; angles in [0,180)" awk -F'\t' '($9<1||$9>3||$12<0||$12>=180){bad=1} END{exit bad}' ev.tsv
check "volumetric = axial + lateral strain" awk -F'\t' '{d=$7-($5+$6); if(d<0)d=-d; if(d>1e-15)bad=1} END{exit bad}' ev.tsv
ng=$(rows run.dem grains)
check "frames: frame 0 + one per event" test "$(rows run.dem frames)" -eq $((n + 1))
check "displacements: every grain in every frame" test "$(rows run.dem displacements)" -eq $(((n + 1) * ng))
check "frame 0 is undeformed" awk '/^section displacements/{f=1;h=0;next} /^section|^end_stream/{f=0} f&&h<2{h++;next} f&&$1==0&&($3!=0||$4!=0||$5!=0){bad=1} END{exit bad}' run.dem
"$BIN/load-step" --check --stats --until-post-peak 0.5 asm.dem >run2.dem 2>/dev/null
check "deterministic: same bytes" cmp -s run.dem run2.dem
"$BIN/load-step" --frames-every 0 --until-post-peak 0.5 asm.dem >f0.dem
pe=$(stat_of peak_event stats.txt)
check "frames-every 0: frames 0, peak and last" test "$(awk '/^section frames/{f=1;h=0;next} /^section|^end_stream/{f=0} f&&h<2{h++;next} f{printf "%s,", $2}' f0.dem)" = "0,$pe,$n,"

# 4. update mode vs --exact over 1000 events (1100 grains)
"$BIN/pack" --grains 1100 --seed 3 | "$BIN/cement" | "$BIN/assemble" >big.dem
"$BIN/load-step" --events 1000 --frames-every 0 --stats big.dem >upd.dem 2>upd.txt
"$BIN/load-step" --events 1000 --frames-every 0 --exact big.dem >exa.dem
check "1000 events in update mode" test "$(rows upd.dem events)" -eq 1000
check "update mode used updates, few refactorizations" awk -v r="$(stat_of refactorizations upd.txt)" 'BEGIN{exit !(r < 50)}'
events upd.dem >u.tsv; events exa.dem >x.tsv
check "exact: 1000 events" test "$(wc -l <x.tsv)" -eq 1000
check "update vs exact: same elements and modes" test "$(cut -f1,8,9 u.tsv | md5sum)" = "$(cut -f1,8,9 x.tsv | md5sum)"
worst=$(paste u.tsv x.tsv | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "update vs exact: load factors agree ($worst <= 1e-8)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'
# the correction solve (default) against a full solve after every update
# (lib/mech_solve.c, correction_solve): the same events, load factors to 1e-9
"$BIN/load-step" --events 1000 --frames-every 0 --solve full --stats big.dem >full.dem 2>full.txt
events full.dem >f.tsv
nc=$(stat_of correction_solves upd.txt)
check "update mode solves by correction ($nc of 1000 events, $(stat_of correction_fallbacks upd.txt) fell back)" \
    test "$nc" -ge 900
check "--solve full: no correction solves" test "$(stat_of correction_solves full.txt)" -eq 0
check "correction vs full solve: same elements and modes" test "$(cut -f1,8,9 u.tsv | md5sum)" = "$(cut -f1,8,9 f.tsv | md5sum)"
worst=$(paste u.tsv f.tsv | awk -F'\t' '{d=($2-$14)/$14; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "correction vs full solve: load factors agree ($worst <= 1e-9)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-9)}'
check "correction solves: residual within --residual-tol ($(stat_of max_residual upd.txt))" \
    awk -v r="$(stat_of max_residual upd.txt)" 'BEGIN{exit !(r <= 1e-10)}'
expect_fail 2 "--solve" "$BIN/load-step" --solve sparse big.dem

# 5. mirrored about x = y (bottom <-> left, top <-> right; held stay held):
# biaxial ratio r on the specimen = ratio 1/r on the mirror, lambda' =
# lambda H / (r W), crack angle' = 90 - angle
"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" >sp.dem
awk 'BEGIN{FS=OFS="\t"}
/^box_width /{sub(/^box_width /,"box_height "); print; next}
/^box_height /{sub(/^box_height /,"box_width "); print; next}
/^section /{split($0,w," "); sec=w[2]; row=-2; print; next}
/^end_stream/{sec=""; print; next}
sec!="" && row==-2 {for(i=1;i<=NF;i++) col[$i]=i; row=-1; print; next}
sec!="" && row==-1 {row=0; print; next}
sec=="grains" {t=$col["x"]; $col["x"]=$col["y"]; $col["y"]=t; print; next}
sec=="bonds" {b=$col["b"]; if(b==-1)b=-3; else if(b==-3)b=-1; else if(b==-2)b=-4; else if(b==-4)b=-2; $col["b"]=b; print; next}
{print}' sp.dem >mirror.dem
"$BIN/assemble" sp.dem | "$BIN/load-step" --events 150 --frames-every 0 >o.dem
"$BIN/assemble" --ratio 0.25 mirror.dem | "$BIN/load-step" --events 150 --frames-every 0 >m.dem
events o.dem >o.tsv; events m.dem >m.tsv
check "mirror: 150 events each" test "$(wc -l <o.tsv)" -eq 150 -a "$(wc -l <m.tsv)" -eq 150
check "mirror: same elements and modes" test "$(cut -f1,8,9 o.tsv | md5sum)" = "$(cut -f1,8,9 m.tsv | md5sum)"
worst=$(paste o.tsv m.tsv | awk -F'\t' '{w0=$2*10/(4*5); d=($14-w0)/w0; if(d<0)d=-d; if(d>w)w=d} END{printf "%.3g", w}')
check "mirror: lambda' = lambda H/(rW) ($worst <= 1e-9)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-9)}'
worst=$(paste o.tsv m.tsv | awk -F'\t' '{a=90-$12; if(a<0)a+=180; d=a-$24; if(d<0)d=-d; if(d>90)d=180-d; if(d>w)w=d} END{printf "%.3g", w}')
check "mirror: angle' = 90 - angle ($worst degrees)" awk -v w="$worst" 'BEGIN{exit !(w <= 1e-6)}'

# 6. collapse: run until no load-bearing path is left: exit 3, every event written
"$BIN/load-step" --frames-every 0 --stats big.dem >col.dem 2>col.txt
rc=$?
check "run to collapse: exit 3" test "$rc" -eq 3
check "collapse message" grep -q "no load-bearing path" col.txt
check "collapse: every event written" test "$(rows col.dem events)" -eq "$(stat_of events col.txt)" -a "$(stat_of events col.txt)" -gt 1000
check "collapse: stream complete" test "$(tail -1 col.dem)" = "end_stream"
check "no NaN anywhere" sh -c '! grep -qi "nan\|inf" col.dem'
# the load-bearing path is searched again only when the last path found is cut
# (lib/engine/events.c, bearing_path_witness); --check verifies every path found is a
# chain of bonds between the platens, and the collapse comes at the same event
"$BIN/load-step" --frames-every 0 --check --stats big.dem >colc.dem 2>colc.txt
rc=$?
check "run to collapse with --check: exit 3 at the same event ($(stat_of events colc.txt))" \
    test "$rc" -eq 3 -a "$(stat_of events colc.txt)" = "$(stat_of events col.txt)"
ns=$(stat_of load_path_searches colc.txt)
check "the load-bearing path is searched again when cut, not at every event ($ns searches, $(stat_of events colc.txt) events)" \
    test "$ns" -gt 2 -a "$ns" -lt "$(stat_of events colc.txt)"
check "run to collapse with --check: the same events" \
    cmp <("$BIN/dem-cat" --section events col.dem) <("$BIN/dem-cat" --section events colc.dem)
# --progress: a line per interval on stderr (logs of batch jobs); the stream is unchanged
"$BIN/load-step" --events 40 --frames-every 0 --progress 1e-9 big.dem >prog.dem 2>prog.txt
"$BIN/load-step" --events 40 --frames-every 0 big.dem >noprog.dem 2>noprog.txt
check "--progress: a line per event at a tiny interval ($(grep -c ': progress: event' prog.txt))" \
    test "$(grep -c '^load-step: progress: event [0-9]* load factor .* peak .* at event [0-9]* axial strain .* seconds ' prog.txt)" -eq 40
check "--progress: the last line is event 40" sh -c "grep ': progress:' prog.txt | tail -1 | grep -q 'event 40 '"
check "--progress: the stream is identical but for its history line" \
    cmp -s <(grep -v '^history load-step' prog.dem) <(grep -v '^history load-step' noprog.dem)
check "no progress lines without --progress off a terminal" test ! -s noprog.txt
expect_fail 2 "--progress" "$BIN/load-step" --progress -1 big.dem
expect_fail 2 "--progress" "$BIN/load-step" --progress soon big.dem
# bad input and usage
printf 'garbage\n' >bad.dem
expect_fail 1 "load-step:" "$BIN/load-step" bad.dem
"$BIN/pack" --width 4 --height 8 | "$BIN/cement" >raw.dem
expect_fail 1 "run assemble first" "$BIN/load-step" raw.dem
"$BIN/assemble" raw.dem | sed 's/^material_e 200$/material_e 100/' >edited.dem
expect_fail 1 "changed after assemble" "$BIN/load-step" edited.dem
expect_fail 2 "--ordering" "$BIN/load-step" --ordering nd asm.dem
# assemble's pins are read back: no refactorization in the build, the same
# run as when load-step finds them itself (pins section emptied)
"$BIN/pack" --seed 4 --grains 300 | "$BIN/cement" | "$BIN/assemble" --loading uniaxial-axial >upin.dem
"$BIN/load-step" --events 40 --stats upin.dem >upin.out 2>upin.st
awk '/^section pins /{n=$3; print "section pins 0"; getline; print; getline; print; for (i = 0; i < n; i++) getline; next} {print}' upin.dem >upin0.dem
"$BIN/load-step" --events 40 --stats upin0.dem >upin0.out 2>upin0.st
check "pins read from the stream: $(stat_of pins upin.st) pins, none found again (pin_rounds 0)" \
    test "$(stat_of pins upin.st)" -ge 1 -a "$(stat_of pin_rounds upin.st)" = 0
check "pins found again without the section: as many, >= 1 refactorization" \
    test "$(stat_of pins upin0.st)" = "$(stat_of pins upin.st)" -a "$(stat_of pin_rounds upin0.st)" -ge 1
check "pins read or found: the same events and frames" \
    cmp -s <(grep -v '^history' upin.out | sed '/^section pins/,/^section /d') <(grep -v '^history' upin0.out | sed '/^section pins/,/^section /d')
awk '/^section pins /{print; getline; print; getline; print; getline; sub(/\t[^\t]*$/, "\t-1"); print; next} {print}' upin.dem >pinneg.dem
expect_fail 1 "stiffness -1 finite and > 0" "$BIN/load-step" pinneg.dem
awk '/^section pins /{print; getline; print; getline; print; getline; sub(/^[0-9]+/, "99999999"); print; next} {print}' upin.dem >pinrange.dem
expect_fail 1 "is not one of the" "$BIN/load-step" pinrange.dem
expect_fail 2 "--until-post-peak" "$BIN/load-step" --until-post-peak 2 asm.dem
expect_fail 2 "--refactor-every" "$BIN/load-step" --refactor-every 0 asm.dem
expect_fail 2 "unknown option" "$BIN/load-step" --bogus asm.dem
"$BIN/load-step" --help >help.txt
check "--help exits 0 and lists --exact" grep -q -- "--exact" help.txt
