# SPDX-License-Identifier: GPL-2.0-or-later
# Bad input for every tool that reads data (pack --from, cement, assemble,
# load-step, flow, crack-stats): truncations, flipped bytes, sections
# reordered or repeated, counts that lie, huge counts, NaN and infinity,
# zero or negative sizes, grains far outside the box, a bond to itself,
# duplicate ids.  Each case asserts exit 1, a message that names the file
# and its line ("f.dem:12:") or byte offset ("f.dem: byte 345:") - or just
# the file for what has no line (a missing section or header key) - and
# empty stdout.  Truncation: here a sample of offsets of every tool's
# input, through the real processes; every byte offset of every seed
# stream (the same specimen) in process, through the tools' library
# paths, by `fuzz_NAME --prefixes` in t_fuzz_regress.
. "$TESTS/lib.sh"

# The specimen: 10 grains, the whole chain (load-step stops at collapse, exit 3).
"$BIN/pack" --grains 10 --seed 3 > p.dem
"$BIN/cement" p.dem > c.dem
"$BIN/assemble" c.dem > a.dem
"$BIN/load-step" --until-post-peak 0.5 a.dem > l.dem; rc=$?
check "load-step on the 10-grain specimen ends (exit 0 or 3)" test "$rc" -eq 0 -o "$rc" -eq 3
"$BIN/flow" l.dem > f.dem 2>/dev/null
for x in p c a l f; do "$BIN/dem-cat" --format binary $x.dem > $x.bin; done
awk '/^section grains/{g=1; n=0; next} g&&/^section/{g=0} g{n++; if(n>2) print $2"\t"$3"\t"$4}' p.dem > p.tsv
BW=$(awk '$1=="box_width"{print $2}' p.dem); BH=$(awk '$1=="box_height"{print $2}' p.dem)
check "specimen streams are there" test -s f.dem -a -s f.bin -a -s p.tsv

# Tools with the stage of the chain they read.
TOOLS="cement:p assemble:c load-step:a flow:l crack-stats:f"
run_tool() { # run_tool TOOL FILE: the tool's ordinary invocation on FILE
    case $1 in
    crack-stats) "$BIN/crack-stats" --pass "$2" ;;
    load-step) "$BIN/load-step" --until-post-peak 0.5 "$2" ;;
    *) "$BIN/$1" "$2" ;;
    esac
}

# expect_bad WHAT FILE SUBSTRING CMD...: exit 1, stderr names FILE with a
# line or byte offset (or, with SUBSTRING starting with '=', just FILE:),
# contains SUBSTRING, and stdout is empty.
expect_bad() {
    local what=$1 file=$2 msg=$3; shift 3
    local where="$file(:[0-9]+:|: byte [0-9]+:)"
    if [ "${msg#=}" != "$msg" ]; then msg=${msg#=}; where="$file(:[0-9]+:|: byte [0-9]+:|:)"; fi
    "$@" > o.tmp 2> e.tmp; local rc=$? head
    if [ "$rc" -eq 1 ] && has_regex e.tmp "$where" && has_fixed e.tmp "$msg" && [ ! -s o.tmp ]; then
        if IFS= read -r -d '' head < e.tmp; then head=$(head -c 160 e.tmp | tr '\n' ' '); else head=${head:0:160}; head=${head//$'\n'/ }; fi
        ok "$what: exit 1, '$head'"
    else
        notok "$what: expected exit 1, '$where' and '$msg', empty stdout -> exit $rc, stderr: $(head -c 300 e.tmp), stdout bytes: $(wc -c < o.tmp)"
    fi
}

# has_regex FILE ERE: grep -qE -- ERE FILE, by bash itself line by line
# (no grep process: ~300 cases) where that is the same (a file without NUL
# bytes), grep otherwise
has_regex() {
    local text= line
    if IFS= read -r -d '' text < "$1"; then grep -qE -- "$2" "$1"; return; fi
    [ -n "$text" ] || return 1
    text=${text%$'\n'}  # the here-string below ends the last line
    while IFS= read -r line || [ -n "$line" ]; do [[ $line =~ $2 ]] && return 0; done <<< "$text"
    return 1
}

# edit SRC SECTION ROW COLUMN VALUE > OUT: one cell of a text stream replaced.
edit() {
    awk -F'\t' -v OFS='\t' -v sec="$2" -v row="$3" -v col="$4" -v val="$5" '
        /^section / { split($0, h, " "); in_sec = (h[2] == sec); n = -3; print; next }
        in_sec { n++
                 if (n == -2) for (i = 1; i <= NF; i++) if ($i == col) c = i
                 if (n == row) $c = val }
        { print }' "$1"
}
# edit_key SRC KEY VALUE > OUT: a header value replaced.
edit_key() { awk -v k="$2" -v v="$3" '!done && $1 == k { print k " " v; next } /^end_header/{done=1} { print }' "$1"; }
# both encodings of an edited text stream: NAME.dem and NAME.bin
both() { "$BIN/dem-cat" --format binary "$1.dem" > "$1.bin" 2>/dev/null; }

# --- truncated at any byte (a sample of offsets per tool and encoding;
# every offset is read in process by the fuzz replay programs) ---------
trunc_all() { # trunc_all TOOL FILE: every sampled prefix of FILE fails
    local tool=$1 f=$2 size step off bad=0 n=0 ext=${2##*.} e rc last first
    local re="cut\\.$ext(:[0-9]+:|: byte [0-9]+:)"
    size=$(wc -c < "$f")
    # A text stream whose last newline is cut still ends in its end_stream
    # line: complete, and accepted.  Every other prefix is incomplete.
    last=$((size - 1)); [ "$ext" = dem ] && last=$((size - 2))
    step=$(( size / 16 + 1 )); first=7
    # under valgrind (DEM_WRAP) each run costs a second: fewer samples
    [ -n "${DEM_WRAP:-}" ] && { step=$(( size / 4 + 1 )); first=2; }
    for off in $(seq 0 $first) $(seq $((first + 1)) "$step" "$last") "$last"; do
        [ "$off" -le "$last" ] || continue
        head -c "$off" "$f" > "cut.$ext"
        run_tool "$tool" "cut.$ext" > o.tmp 2> e.tmp; rc=$?
        e=; read -r -d '' e < e.tmp
        n=$((n + 1))
        if [ "$rc" -ne 1 ] || [ -s o.tmp ] || ! [[ "$e" =~ $re ]]; then
            notok "$tool: $f cut at byte $off: exit $rc, stderr ${e:0:200}, stdout $(wc -c < o.tmp) bytes"
            bad=$((bad + 1))
        fi
    done
    [ "$bad" -eq 0 ] && ok "$tool: $f truncated at $n offsets in 0..$last: exit 1, file and line/byte named, no output"
}
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    trunc_all "$t" "$s.dem"
    trunc_all "$t" "$s.bin"
done
# pack --from: every byte offset of the TSV that falls inside a line (a
# cut at a line boundary, or after a radius's first digit, is a smaller
# valid packing; a short line is an error naming file:line)
head -n 4 p.tsv > p4.tsv
bad=0; n=0; tsv=$(< p4.tsv); re='cut\.tsv:[0-9]+:'
stride=1; [ -n "${DEM_WRAP:-}" ] && stride=9
for ((off = 1; off < ${#tsv}; off += stride)); do
    part=${tsv:0:off}; line=${part##*$'\n'}
    [ -z "$line" ] && continue
    read -r -a fields <<< "$line"
    [ "${#fields[@]}" -eq 3 ] && continue
    printf '%s' "$part" > cut.tsv; n=$((n + 1))
    "$BIN/pack" --width "$BW" --height "$BH" --from cut.tsv > o.tmp 2> e.tmp; rc=$?
    e=; read -r -d '' e < e.tmp
    if [ "$rc" -ne 1 ] || [ -s o.tmp ] || ! [[ "$e" =~ $re ]]; then
        notok "pack --from p4.tsv cut at byte $off: exit $rc, stderr ${e:0:200}"; bad=1
    fi
done
[ "$bad" -eq 0 ] && ok "pack --from: all $n cuts inside a line of p4.tsv (4 grains) fail with file:line, no output"

# --- bytes flipped ---------------------------------------------------------
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    sed '1s/^DEMSTREAM/DEMSTRXAM/' $s.dem > flip-magic.dem
    expect_bad "$t: flipped magic" flip-magic.dem "not a DEM stream" run_tool "$t" flip-magic.dem
    printf 'X' | cat - <(tail -c +2 $s.bin) > flip-magic.bin
    expect_bad "$t: flipped magic (binary)" flip-magic.bin "not a DEM stream" run_tool "$t" flip-magic.bin
    awk '/^section grains/{g=1; print; next} g==1{sub(/^id\t/, "iq\t"); g=2} {print}' $s.dem > flip-col.dem
    expect_bad "$t: flipped column name (no 'id' in grains)" flip-col.dem "=id" run_tool "$t" flip-col.dem
    sed '0,/^i\tf\tf\tf$/s//i\tf\tf\tg/' $s.dem > flip-type.dem
    expect_bad "$t: flipped column type" flip-type.dem "has type 'g'" run_tool "$t" flip-type.dem
    # a digit of grain 3's x turned into a letter
    x3=$(awk -F'\t' '/^section grains/{g=1;n=-3;next} g{n++; if(n==3){print $2; exit}}' $s.dem)
    edit $s.dem grains 3 x "$(echo "$x3" | sed 's/[0-9]/o/2')" > flip-digit.dem
    expect_bad "$t: flipped digit in a row" flip-digit.dem "is not a number" run_tool "$t" flip-digit.dem
    # binary: the first data byte of row 1's x made into a NaN
    off=$(( $(grep -abo "$(printf 'i\tf\tf\tf\n')" $s.bin | head -1 | cut -d: -f1) + 8 + 32 + 8 ))
    cp $s.bin flip-nan.bin
    printf '\x01\x00\x00\x00\x00\x00\xf8\x7f' | dd of=flip-nan.bin bs=1 seek="$off" conv=notrunc 2>/dev/null
    expect_bad "$t: binary NaN in grains row 1" flip-nan.bin "non-finite value" run_tool "$t" flip-nan.bin
done

# --- sections reordered or repeated -------------------------------------
# Sections are found by name: grains moved after every other section
# gives the same result.
awk '/^section grains/{g=1; gr=""} /^section /&&!/^section grains/{g=0} /^end_stream/{printf "%s", gr} g{gr=gr $0 "\n"; next} {print}' c.dem > reorder.dem
"$BIN/assemble" c.dem 2>/dev/null | "$BIN/dem-cat" --section springs > s1.tsv
"$BIN/assemble" reorder.dem 2>/dev/null | "$BIN/dem-cat" --section springs > s2.tsv
check "assemble: grains moved after bonds gives the same springs" sh -c 'test -s s1.tsv && cmp -s s1.tsv s2.tsv'
check "reordered stream really is reordered" test "$(grep -m1 -n '^section grains' reorder.dem | cut -d: -f1)" -gt "$(grep -m1 -n '^section bonds' reorder.dem | cut -d: -f1)"
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    awk '/^section grains/{g=1} /^section /&&!/^section grains/{g=0} g{gr=gr $0 "\n"} /^end_stream/{printf "%s", gr} {print}' $s.dem > repeat.dem
    expect_bad "$t: grains section repeated" repeat.dem "duplicate section 'grains'" run_tool "$t" repeat.dem
done
expect_bad "assemble: bonds section missing" p.dem "=missing section 'bonds'" "$BIN/assemble" p.dem
expect_bad "load-step: not assembled" c.dem "=run assemble first" "$BIN/load-step" c.dem
expect_bad "crack-stats: no events" a.dem "=events" "$BIN/crack-stats" --pass a.dem

# --- counts that lie --------------------------------------------------------
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    sed 's/^section grains 10$/section grains 11/' $s.dem > count-more.dem
    expect_bad "$t: grains count 11 for 10 rows" count-more.dem "declares 11 rows" run_tool "$t" count-more.dem
    sed 's/^section grains 10$/section grains 9/' $s.dem > count-less.dem
    expect_bad "$t: grains count 9 for 10 rows" count-less.dem "expected 'section NAME ROWS' or end_stream" run_tool "$t" count-less.dem
    sed '0,/^section grains 10 4 320$/s//section grains 10 4 312/' $s.bin > count-bytes.bin
    expect_bad "$t: binary byte count that does not match" count-bytes.bin "does not match" run_tool "$t" count-bytes.bin
    sed '0,/^section grains 10 4 320$/s//section grains 11 4 352/' $s.bin > count-rows.bin
    expect_bad "$t: binary rows 11 for 10" count-rows.bin "section 'grains'" run_tool "$t" count-rows.bin
done
for tp in assemble:c load-step:a flow:l crack-stats:f; do
    t=${tp%%:*}; s=${tp#*:}
    edit $s.dem bonds 2 b 10 > bond-range.dem
    expect_bad "$t: bond to grain 10 of 10" bond-range.dem "grain" run_tool "$t" bond-range.dem; both bond-range
    expect_bad "$t: bond to grain 10 of 10 (binary)" bond-range.bin "grain" run_tool "$t" bond-range.bin
    edit $s.dem bonds 2 b -7 > bond-wall.dem
    expect_bad "$t: bond to wall code -7" bond-wall.dem "-7" run_tool "$t" bond-wall.dem
done
sed 's/^section springs 26$/section springs 25/' a.dem | awk '/^section springs/{s=1} s&&/^25\t/{s=0; next} {print}' > springs.dem
expect_bad "load-step: springs for 25 of 26 bonds" springs.dem "springs/skeleton have 25/10 rows" "$BIN/load-step" springs.dem
edit l.dem displacements 3 grain 99 > disp.dem
expect_bad "flow: displacement of grain 99 of 10" disp.dem "99" "$BIN/flow" disp.dem
expect_bad "crack-stats: displacement of grain 99 of 10" disp.dem "99" "$BIN/crack-stats" --pass disp.dem
edit f.dem events 1 element 500 > ev.dem
expect_bad "crack-stats: event on element 500" ev.dem "500" "$BIN/crack-stats" --pass ev.dem
edit f.dem frames 2 event 77 > fr.dem
expect_bad "crack-stats: frame of event 77 of 4" fr.dem "77" "$BIN/crack-stats" --pass fr.dem

# --- huge counts: rejected before any allocation of that size --------------
# A text section is read row by row (memory grows with the rows present);
# a binary section's byte count is checked against the rows and capped at
# DEM_MAX_ROWS rows, and the data is read in chunks, so a lie costs nothing.
# ulimit -v proves it where no sanitizer reserves shadow memory.
lim() { if [ -z "${DEM_WRAP:-}" ] && [[ "$BIN" != *asan* ]]; then (ulimit -v 1000000; "$@"); else "$@"; fi; }
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    sed 's/^section grains 10$/section grains 1999999999/' $s.dem > huge.dem
    expect_bad "$t: text grains count 1999999999" huge.dem "declares 1999999999 rows" lim run_tool "$t" huge.dem
    sed '0,/^section grains 10 4 320$/s//section grains 1999999999 4 63999999968/' $s.bin > huge.bin
    expect_bad "$t: binary grains count 1999999999 (64 GB)" huge.bin "truncated: section 'grains' got" lim run_tool "$t" huge.bin
    sed '0,/^section grains 10 4 320$/s//section grains 99999999999 4 3199999999968/' $s.bin > cap.bin
    expect_bad "$t: binary grains count over the cap" cap.bin "over the limit" lim run_tool "$t" cap.bin
done

# --- NaN and infinity ---------------------------------------------------------
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    edit $s.dem grains 4 y nan > nan.dem
    expect_bad "$t: NaN grain centre" nan.dem "non-finite value 'nan'" run_tool "$t" nan.dem
    edit $s.dem grains 4 r -inf > inf.dem
    expect_bad "$t: -inf radius" inf.dem "non-finite value '-inf'" run_tool "$t" inf.dem
    edit_key $s.dem box_width inf > boxinf.dem
    expect_bad "$t: infinite box width" boxinf.dem "=box_width" run_tool "$t" boxinf.dem
done
printf '0.5\t0.5\tnan\n' > nan.tsv
expect_bad "pack --from: NaN radius" nan.tsv "nan" "$BIN/pack" --from nan.tsv
printf '0.5\tinf\t0.2\n' > inf.tsv
expect_bad "pack --from: infinite y" inf.tsv "inf" "$BIN/pack" --from inf.tsv

# --- zero or negative sizes ---------------------------------------------------
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    edit $s.dem grains 5 r 0 > r0.dem; both r0
    expect_bad "$t: radius 0" r0.dem "radius" run_tool "$t" r0.dem
    expect_bad "$t: radius 0 (binary)" r0.bin "radius" run_tool "$t" r0.bin
    edit $s.dem grains 5 r -0.2 > rneg.dem
    expect_bad "$t: radius -0.2" rneg.dem "radius" run_tool "$t" rneg.dem
    edit_key $s.dem box_height 0 > box0.dem
    expect_bad "$t: box height 0" box0.dem "=box_height" run_tool "$t" box0.dem
    edit_key $s.dem box_width -10 > boxneg.dem
    expect_bad "$t: box width -10" boxneg.dem "=box_width" run_tool "$t" boxneg.dem
done
for tp in assemble:c load-step:a flow:l crack-stats:f; do
    t=${tp%%:*}; s=${tp#*:}
    edit $s.dem bonds 3 width 0 > w0.dem; both w0
    expect_bad "$t: bond width 0" w0.dem "width" run_tool "$t" w0.dem
    expect_bad "$t: bond width 0 (binary)" w0.bin "width" run_tool "$t" w0.bin
    edit $s.dem bonds 3 length -1 > lneg.dem
    expect_bad "$t: bond length -1" lneg.dem "length" run_tool "$t" lneg.dem
done
printf '0.5\t0.5\t0\n' > r0.tsv
expect_bad "pack --from: radius 0" r0.tsv "radius" "$BIN/pack" --from r0.tsv
printf '0.5\t0.5\t-0.1\n' > rneg.tsv
expect_bad "pack --from: radius -0.1" rneg.tsv "radius" "$BIN/pack" --from rneg.tsv

# --- grains far outside the box ------------------------------------------------
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    edit $s.dem grains 6 x 1e6 > far.dem; both far
    expect_bad "$t: grain at x = 1e6 mm" far.dem "box" run_tool "$t" far.dem
    expect_bad "$t: grain at x = 1e6 mm (binary)" far.bin "box" run_tool "$t" far.bin
    edit $s.dem grains 6 y -1e300 > farneg.dem
    expect_bad "$t: grain at y = -1e300 mm" farneg.dem "box" run_tool "$t" farneg.dem
done
printf '1e6\t0.5\t0.2\n' > far.tsv
expect_bad "pack --from: grain at x = 1e6" far.tsv "box" "$BIN/pack" --from far.tsv

# --- a box absurd for its grains (issue 35 item 11): at most 10 x the grains'
# extent on each side (docs/FORMAT.md), refused at reading, naming the key ----
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    edit_key $s.dem box_width 1e14 > boxwide.dem; both boxwide
    expect_bad "$t: box width 1e14 for grains within 10 mm" boxwide.dem \
        "=header key 'box_width' 1e+14 is inconsistent with the grains: more than 10 x their extent in x" run_tool "$t" boxwide.dem
    expect_bad "$t: box width 1e14 (binary)" boxwide.bin "=header key 'box_width' 1e+14 is inconsistent" run_tool "$t" boxwide.bin
    edit_key $s.dem box_height 1e14 > boxtall.dem
    expect_bad "$t: box height 1e14" boxtall.dem \
        "=header key 'box_height' 1e+14 is inconsistent with the grains: more than 10 x their extent in y" run_tool "$t" boxtall.dem
done
# the bound itself: one grain spanning [0, 1] x [0, 1]; a box 10 x 10 is read,
# 10.000001 is not (either side)
box_stream() { printf 'DEMSTREAM 1 text\nbox_width %s\nbox_height %s\nend_header\nsection grains 1\nid\tx\ty\tr\ni\tf\tf\tf\n0\t0.5\t0.5\t0.5\nend_stream\n' "$1" "$2"; }
box_stream 10 10 > box10.dem
"$BIN/cement" box10.dem > box10.out 2> box10.err; rc=$?
check "a box of 10 x the grains' extent is read (cement exit $rc, $(head -c 100 box10.err))" test "$rc" -eq 0 -a -s box10.out
box_stream 10.000001 10 > box10w.dem
expect_bad "cement: box width 10.000001 for an extent of 1 mm" box10w.dem "=header key 'box_width' 10.000001 is inconsistent with the grains: more than 10 x their extent in x (0 to 1 mm: 1 mm" "$BIN/cement" box10w.dem
box_stream 10 10.000001 > box10h.dem
expect_bad "cement: box height 10.000001 for an extent of 1 mm" box10h.dem "=header key 'box_height' 10.000001 is inconsistent" "$BIN/cement" box10h.dem
# pack --from does not apply the rule (it writes what it is given; the next
# reader refuses): a box 20 x the grains' extent is packed, cement refuses it
printf '1\t1\t0.5\n2\t1\t0.5\n' > boxwide.tsv
"$BIN/pack" --from boxwide.tsv --width 40 --height 10 > boxwide.dem
expect_bad "cement after pack --from --width 40 for grains 2 mm across" boxwide.dem "=header key 'box_width' 40 is inconsistent with the grains: more than 10 x their extent in x (0.5 to 2.5 mm: 2 mm" \
    "$BIN/cement" boxwide.dem

# --- a bond to itself, duplicate ids -------------------------------------------
for tp in assemble:c load-step:a flow:l crack-stats:f; do
    t=${tp%%:*}; s=${tp#*:}
    a=$(awk -F'\t' '/^section bonds/{g=1;n=-3;next} g{n++; if(n==4){print $2; exit}}' $s.dem)
    edit $s.dem bonds 4 b "$a" > self.dem; both self
    expect_bad "$t: bond to itself" self.dem "bond to itself" run_tool "$t" self.dem
    expect_bad "$t: bond to itself (binary)" self.bin "bond to itself" run_tool "$t" self.bin
    edit $s.dem bonds 5 id 4 > dupb.dem
    expect_bad "$t: duplicate bond id" dupb.dem "duplicate id 4" run_tool "$t" dupb.dem
    # the same pair of grains bonded twice (bond 6 made a copy of bond 5)
    a5=$(awk -F'\t' '/^section bonds/{g=1;n=-3;next} g{n++; if(n==5){print $2"\t"$3; exit}}' $s.dem)
    edit $s.dem bonds 6 a "${a5%%$'\t'*}" | { cat > tmp.dem; edit tmp.dem bonds 6 b "${a5#*$'\t'}"; } > dup-pair.dem
    expect_bad "$t: two bonds between the same grains" dup-pair.dem "bond" run_tool "$t" dup-pair.dem
done
for tp in $TOOLS; do
    t=${tp%%:*}; s=${tp#*:}
    edit $s.dem grains 7 id 2 > dupg.dem; both dupg
    expect_bad "$t: duplicate grain id" dupg.dem "duplicate id 2" run_tool "$t" dupg.dem
    expect_bad "$t: duplicate grain id (binary)" dupg.bin "duplicate id 2" run_tool "$t" dupg.bin
done
# two grains at the same place (pack --from, cement: overlaps are refused)
{ cat p.tsv; head -n 1 p.tsv; } > dup.tsv
expect_bad "pack --from: the same grain twice" dup.tsv "overlap" "$BIN/pack" --width "$BW" --height "$BH" --from dup.tsv
g0=$(awk -F'\t' '/^section grains/{g=1;n=-3;next} g{n++; if(n==0){print $2" "$3" "$4; exit}}' p.dem)
read -r gx gy gr <<< "$g0"
edit p.dem grains 1 x "$gx" > tmp.dem; edit tmp.dem grains 1 y "$gy" > tmp2.dem; edit tmp2.dem grains 1 r "$gr" > samepos.dem
expect_bad "cement: two grains at the same centre" samepos.dem "overlap" "$BIN/cement" samepos.dem

# --- pack --from: more malformed tables ------------------------------------------
printf '0.5\t0.5\n' > few.tsv
expect_bad "pack --from: two fields" few.tsv "few.tsv:1:" "$BIN/pack" --from few.tsv
printf '0.5\t0.5\t0.2\t9\n' > many.tsv
expect_bad "pack --from: four fields" many.tsv "many.tsv:1:" "$BIN/pack" --from many.tsv
printf '# c\n0.5\t0.5x\t0.2\n' > word.tsv
expect_bad "pack --from: not a number" word.tsv "word.tsv:2:" "$BIN/pack" --from word.tsv
printf '0.5\t0.5\t0.2\n' | head -c 9 > cut.tsv
expect_bad "pack --from: last line cut" cut.tsv "cut.tsv:1:" "$BIN/pack" --from cut.tsv
printf '0.5\t0.5\t1e999\n' > big.tsv
expect_bad "pack --from: radius 1e999" big.tsv "big.tsv:1:" "$BIN/pack" --from big.tsv
: > empty.tsv
expect_bad "pack --from: empty file" empty.tsv "=empty.tsv" "$BIN/pack" --from empty.tsv
expect_bad "pack --from: a stream instead of a table" p.dem "p.dem:1:" "$BIN/pack" --from p.dem
expect_bad "pack --from: missing file" nosuch.tsv "=nosuch.tsv" "$BIN/pack" --from nosuch.tsv

# --- bad options: exit 2, the message, no output (option parsing is also
# fuzzed in process: tests/fuzz_opt.c on opt_parse_r) ---------------------
for t in pack cement assemble load-step flow crack-stats dem-cat; do
    expect_fail 2 "unknown option '--nope'" "$BIN/$t" --nope
    expect_fail 2 "option --format needs a value" "$BIN/$t" --format
    expect_fail 2 "is not one of auto|text|binary" "$BIN/$t" --format xml
    expect_fail 2 "option --stats=FILE needs a file name after '='" "$BIN/$t" --stats=
    expect_fail 2 "options are long" "$BIN/$t" -x
done
for t in cement assemble load-step flow crack-stats; do
    expect_fail 2 "unexpected argument 'two.dem'" "$BIN/$t" --stats one.dem two.dem
done
expect_fail 2 "unexpected argument 'p.dem'" "$BIN/pack" p.dem
expect_fail 2 "'1e3' is not an integer" "$BIN/pack" --grains 1e3
expect_fail 2 "99999999999 is outside" "$BIN/pack" --seed 99999999999
expect_fail 2 "'nan' is not a finite number" "$BIN/cement" --ratio nan
expect_fail 2 "'0x' is not a finite number" "$BIN/cement" --ratio=0x
expect_fail 2 "-1 is outside" "$BIN/assemble" --E -1
expect_fail 2 "3000000000 is outside" "$BIN/load-step" --events 3000000000
expect_fail 2 "frames-at" "$BIN/load-step" --frames-at 2 a.dem
expect_fail 2 "0 is outside" "$BIN/flow" --pcg-tol 0
expect_fail 2 "0 is outside" "$BIN/crack-stats" --grid 0 --stats f.dem
expect_fail 2 "does not divide 180" "$BIN/crack-stats" --angle-bin 7 --stats f.dem
expect_fail 2 "specimen-at" "$BIN/crack-stats" --specimen-at bogus --stats f.dem

# --- issue 18, item 9: one number rule, ranges that name file, row, bond ----
# The rule (docs/FORMAT.md "Numbers", dem_parse_double in lib/stream.c):
# decimal only, no hex, no inf/nan, subnormals accepted, for the stream
# reader, the option parser and pack --from alike.
# A bond wider than the cement layers allow (before: exit 4 "could not
# restrain the rigid modes of the skeleton", no file or bond named).
edit a.dem bonds 2 width 1e308 > wbig.dem
expect_bad "load-step: bond width 1e308" wbig.dem "bond 2: width 1e+308 is wider than the cement layers allow" \
    "$BIN/load-step" wbig.dem
edit c.dem bonds 2 width 1e308 > cwbig.dem
expect_bad "assemble: bond width 1e308" cwbig.dem "bond 2: width 1e+308 is wider than the cement layers allow" \
    "$BIN/assemble" cwbig.dem
# ... a length below cement's l_min (a subnormal: a number, but no bond length)
edit a.dem bonds 2 length 1e-320 > ltiny.dem
expect_bad "load-step: bond length 1e-320" ltiny.dem "bond 2: length 9.99989e-321 is below l_min" \
    "$BIN/load-step" ltiny.dem
edit c.dem bonds 2 length 1e-320 > cltiny.dem
expect_bad "assemble: bond length 1e-320" cltiny.dem "bond 2: length 9.99989e-321 is below l_min" \
    "$BIN/assemble" cltiny.dem
edit c.dem bonds 2 length 1e300 > clbig.dem
expect_bad "assemble: bond length 1e300" clbig.dem "bond 2: length 1e+300 is longer than the cement layers reach" \
    "$BIN/assemble" clbig.dem
# crack-stats: a strain bin that gives too many intervals is a usage error
# (exit 2), its numbers in %g (before: exit 1 and a 300-digit number)
expect_fail 2 "bad value for --strain-bin: 1e-300 gives " "$BIN/crack-stats" --strain-bin 1e-300 --out sb f.dem
"$BIN/crack-stats" --strain-bin 1e-300 --out sb f.dem 2> sb.err
check "crack-stats --strain-bin 1e-300: no number longer than 20 digits in the message" \
    test -z "$(grep -oE '[0-9]{21,}' sb.err)"
# hexadecimal is not a number: stream cells, header values, options, pack --from
edit p.dem grains 1 x 0x1p0 > hex.dem
expect_bad "cement: hex float in a stream cell" hex.dem "column 'x': '0x1p0' is not a number (not a decimal number)" \
    "$BIN/cement" hex.dem
edit_key p.dem box_width 0x10 > hexkey.dem
expect_bad "cement: hex header value" hexkey.dem "=header key 'box_width': '0x10' is not a finite number" \
    "$BIN/cement" hexkey.dem
expect_fail 2 "bad value for --ratio: '0x1p-2' is not a finite number (not a decimal number)" "$BIN/cement" --ratio 0x1p-2 p.dem
printf '1\t0x1\t0.3\n' > hex.tsv
expect_bad "pack --from: hex float" hex.tsv "hex.tsv:1: field 2 '0x1' is not a finite number (not a decimal number)" \
    "$BIN/pack" --from hex.tsv
# a subnormal is a number everywhere: the stream reader and pack --from
# accept it, and an option takes it to its range check (before: pack --from
# and the options called 1e-320 "not a finite number")
printf '1\t1\t1e-320\n' > sub.tsv
"$BIN/pack" --from sub.tsv --width 2 --height 2 > sub.dem 2> sub.err; rc=$?
check "pack --from: radius 1e-320 is read (exit $rc, $(head -c 100 sub.err))" test "$rc" -eq 0
check "pack --from: radius 1e-320 is written and read back by the stream reader" \
    test "$("$BIN/dem-cat" --section grains sub.dem | awk 'NR == 2 { print $4 }')" = "9.99988867182683e-321"
expect_fail 2 "bad value for --ratio: 9.99989e-321 is outside [1e-06, 100]" "$BIN/cement" --ratio 1e-320 p.dem
# a nonzero number that rounds to 0 is not taken as 0
edit p.dem grains 1 x 1e-400 > tiny.dem
expect_bad "cement: 1e-400 in a stream cell" tiny.dem "'1e-400' is not a number (nonzero but below the smallest double" \
    "$BIN/cement" tiny.dem
expect_fail 2 "'1e-400' is not a finite number (nonzero but below the smallest double" "$BIN/cement" --ratio 1e-400 p.dem
# integers: decimal digits, no leading space (strtoll took ' 5')
edit p.dem grains 1 id ' 1' > spint.dem
expect_bad "cement: ' 1' in an integer column" spint.dem "column 'id': ' 1' is not an integer" "$BIN/cement" spint.dem
expect_fail 2 "' 5' is not an integer" "$BIN/pack" --grains ' 5'
# the options parsed by the tools themselves follow the rule too
expect_fail 2 "--frames-at: bad entry at '0x.8'" "$BIN/load-step" --frames-at 0x.8 a.dem
expect_fail 2 "--specimen-at: 'pre:0x1': fraction of the peak" "$BIN/crack-stats" --specimen-at pre:0x1 --stats f.dem
expect_fail 2 "--specimen-at: '0x1' is not an event number" "$BIN/crack-stats" --specimen-at 0x1 --stats f.dem
