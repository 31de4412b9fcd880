# SPDX-License-Identifier: GPL-2.0-or-later
# The stream format: lossless round trips between encodings, and one check
# per malformed-input case (exit 1, a message naming file and line or byte,
# nothing on stdout).  Tool under test: dem-cat (the plain reader/converter).
. "$TESTS/lib.sh"
C="$BIN/dem-cat"
good() {
    printf 'DEMSTREAM 1 text\nbox_width 10\nbox_height 20\nend_header\n'
    printf 'section grains 3\nid\tx\ty\tr\ni\tf\tf\tf\n'
    printf '0\t1\t1\t0.25\n1\t2.5\t1.0000000000000002\t0.3\n2\t0.1\t4.94065645841247e-324\t0.2\n'
    printf 'section bonds 1\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n0\t0\t1\t0.2\t0.01\t0.95\n'
    printf 'end_stream\n'
}
good > g.dem
"$C" g.dem > g1.dem
check "text re-encoded as text is byte-identical" cmp -s g.dem g1.dem
"$C" --format binary g.dem > g.bin
"$C" --format text g.bin > g2.dem
check "text -> binary -> text is byte-identical" cmp -s g.dem g2.dem
"$C" --format binary g2.dem > g2.bin
check "binary -> text -> binary is byte-identical" cmp -s g.bin g2.bin
"$C" < g.bin > g3.bin
check "binary from stdin passes through unchanged" cmp -s g.bin g3.bin
check "section extraction is plain TSV" test "$("$C" --section grains g.bin | sed -n 3p)" = "$(printf '1\t2.5\t1.0000000000000002\t0.3')"

# one file per malformed case: name, expected message substring, content
bad() { # bad NAME MESSAGE  (content on stdin)
    cat > "$1.dem"
    expect_fail 1 "$2" "$C" "$1.dem"
}
good | sed '1s/.*/DEMSTREAN 1 text/' > m.dem; expect_fail 1 "m.dem:1: not a DEM stream" "$C" m.dem
good | sed '1s/.*/DEMSTREAM 2 text/' | bad version "version.dem:1: unsupported format version 2"
good | sed '1s/.*/DEMSTREAM 1 ascii/' | bad encoding "encoding.dem:1: unknown encoding 'ascii'"
good | sed '/end_header/d' | bad no_end_header "no_end_header.dem:"
good | sed '2a box_width 11' | bad dup_key "dup_key.dem:3: duplicate header key 'box_width'"
good | sed '2a Box_width 11' | bad bad_key "bad_key.dem:3: bad header key"
good | sed '2a lonely' | bad kv "kv.dem:3: header line is not 'key value'"
{ good | sed '$d'; printf 'section grains 1\nid\ni\n0\nend_stream\n'; } | bad dup_section "dup_section.dem:15: duplicate section 'grains'"
good | sed 's/^section grains 3/section grains 4/' | bad too_few_rows "too_few_rows.dem:11: section 'grains' declares 4 rows, got 3"
good | sed 's/^section grains 3/section grains 2/' | bad too_many_rows "too_many_rows.dem:10: expected 'section NAME ROWS' or end_stream"
good | sed 's/^1\t2.5/1\t2.5x/' | bad not_number "not_number.dem:9: section 'grains', column 'x': '2.5x' is not a number"
good | sed 's/^1\t2.5/1\tnan/' | bad nan "nan.dem:9: section 'grains', column 'x': non-finite value 'nan'"
good | sed 's/^1\t2.5/1\tinf/' | bad inf "inf.dem:9: section 'grains', column 'x': non-finite value 'inf'"
good | sed 's/^1\t2.5/1\t1e999/' | bad overflow "overflow.dem:9: section 'grains', column 'x': '1e999' is not a number"
good | sed 's/^1\t2.5/1.5\t2.5/' | bad not_int "not_int.dem:9: section 'grains', column 'id': '1.5' is not an integer"
good | sed 's/^1\t2.5\t1.0000000000000002\t0.3/1\t2.5\t1/' | bad few_fields "few_fields.dem:9: section 'grains': 3 fields where 4 columns are declared"
good | sed 's/^1\t2.5\t1.0000000000000002\t0.3/1\t2.5\t1\t0.3\t9/' | bad many_fields "many_fields.dem:9: section 'grains': 5 fields where 4 columns"
good | sed 's/^1\t2.5\t1.0000000000000002\t0.3/1\t\t1\t0.3/' | bad empty_field "empty_field.dem:9: section 'grains', column 'x': empty field"
good | sed '7s/.*/i\tf\tf\tq/' | bad bad_type "bad_type.dem:7: section 'grains': column 'r' has type 'q'"
good | sed '7s/.*/i\tf\tf/' | bad type_count "type_count.dem:7: section 'grains': 3 column types for 4 columns"
good | sed '6s/.*/id\tx\tx\tr/' | bad dup_col "dup_col.dem:6: section 'grains': duplicate column 'x'"
good | sed '$d' | bad no_end "no_end.dem:14: truncated: stream has no end_stream line"
{ good; echo junk; } | bad after_end "after_end.dem:16: data after end_stream"
good | sed 's/^section grains 3/section grains three/' | bad section_line "section_line.dem:5: malformed section line"
good | sed 's/^section grains 3/section Grains 3/' | bad section_name "section_name.dem:5: bad section name"
good | sed 's/^section grains 3/sektion grains 3/' | bad not_section "not_section.dem:5: expected 'section NAME ROWS' or end_stream"
: > empty.dem; expect_fail 1 "empty.dem:0: empty input" "$C" empty.dem
expect_fail 1 "nosuch.dem: cannot open" "$C" nosuch.dem
# binary damage
size=$(wc -c < g.bin)
for cut in 10 40 60 100 130 $((size - 30)) $((size - 5)) $((size - 1)); do
    head -c "$cut" g.bin > cut.bin
    expect_fail 1 "cut.bin:" "$C" cut.bin
done
data=$(( $(grep -abo "$(printf 'i\tf\tf\tf')" g.bin | head -1 | cut -d: -f1) + 8 ))
head -c $((data + 42)) g.bin > cut42.bin
expect_fail 1 "cut42.bin: byte $data: truncated: section 'grains' got 42 of 96 bytes" "$C" cut42.bin
sed '0,/^section grains 3 4 96$/s//section grains 3 4 95/' g.bin > count.bin
expect_fail 1 "count.bin:5: section 'grains': byte count 95 does not match 3 rows x 4 columns x 8" "$C" count.bin
sed '0,/^section grains 3 4 96$/s//section grains 999999999 4 31999999968/' g.bin > huge.bin
expect_fail 1 "truncated: section 'grains' got" "$C" huge.bin
sed '0,/^section grains 3 4 96$/s//section grains 9999999999 4 319999999968/' g.bin > cap.bin
expect_fail 1 "over the limit" "$C" cap.bin
# a NaN planted in binary data: x of row 1 (offset of data + 1*32 + 8)
off=$((data + 40))
cp g.bin nan.bin; printf '\x00\x00\x00\x00\x00\x00\xf8\x7f' | dd of=nan.bin bs=1 seek="$off" conv=notrunc 2>/dev/null
expect_fail 1 "nan.bin: byte $off: section 'grains', row 1, column 'x': non-finite value" "$C" nan.bin
# output failures
expect_fail 1 "error writing standard output" sh -c "\"$C\" g.dem > /dev/full"
# usage
expect_fail 2 "unknown option '--nope'" "$C" --nope g.dem
# a section the stream does not have: the message lists those it has, in order
expect_fail 1 "cement_small.dem: no section 'nosuch' (its sections: grains, bonds)" "$C" --section nosuch "$FIXTURES/cement_small.dem"
printf 'DEMSTREAM 1 text\nbox_width 1\nend_header\nend_stream\n' > nosec.dem
expect_fail 1 "nosec.dem: no section 'grains' (its sections: none)" "$C" --section grains nosec.dem
expect_fail 2 "unexpected argument" "$C" g.dem g.dem
expect_fail 2 "bad value for --format" "$C" --format xml g.dem

# --- issue 18, item 4: a reader that closes early is not an error ---------
# 60 000 events (0.6 MB of TSV, ten times what a pipe holds): under pipefail,
# `dem-cat --section events big.dem | head -1` exits 0 with nothing on
# stderr, every time (before: "Broken pipe", exit 1, in most runs).
awk 'BEGIN { print "DEMSTREAM 1 text"; print "end_header"; print "section events 60000"
             print "event\tload_factor"; print "i\tf"
             for (i = 1; i <= 60000; i++) printf "%d\t%.6f\n", i, i * 0.001; print "end_stream" }' > big.dem
for what in "--section events" "--format binary" ""; do
    n=0
    for i in $(seq 20); do
        (set -o pipefail; "$C" $what big.dem 2> epipe.err | head -1 > /dev/null) && [ ! -s epipe.err ] && n=$((n + 1))
    done
    check "dem-cat $what big.dem | head -1 under pipefail: exit 0, stderr empty in $n of 20 runs" test "$n" -eq 20
done
expect_fail 1 "error writing standard output: No space left on device" sh -c "\"$C\" --section events big.dem > /dev/full"

# --- issue 18, item 3: reading is linear in the number of sections --------
# 100 000 empty sections: 51 s before (a scan of the section list per
# section), 0.2-1.7 s after (idle to busy machine); the quadratic code needs 51 s or more.
awk 'BEGIN { print "DEMSTREAM 1 text"; print "end_header"
             for (i = 0; i < 100000; i++) printf "section s%d 0\nx\ni\n", i; print "end_stream" }' > many.dem
limit=10; [ -n "${DEM_WRAP:-}" ] && limit=300
t0=$(date +%s.%N)
timeout "$limit" "$C" many.dem > many.out; rc=$?
t1=$(date +%s.%N)
check "dem-cat on 100 000 empty sections: exit 0 within ${limit} s (took $(echo "$t1 - $t0" | bc) s, exit $rc)" test "$rc" -eq 0
check "dem-cat on 100 000 empty sections: output identical" cmp -s many.dem many.out
# ... and a duplicate among them is still found, at its line
sed '$d' many.dem > dup.dem; printf 'section s77777 0\nx\ni\nend_stream\n' >> dup.dem
expect_fail 1 "dup.dem:300003: duplicate section 's77777'" timeout "$limit" "$C" dup.dem
# 100 000 header keys: the same for the duplicate-key check
awk 'BEGIN { print "DEMSTREAM 1 text"; for (i = 0; i < 100000; i++) printf "k%d %d\n", i, i
             print "end_header"; print "end_stream" }' > keys.dem
timeout "$limit" "$C" keys.dem > keys.out; rc=$?
check "dem-cat on 100 000 header keys: exit 0 within ${limit} s, identical (exit $rc)" cmp -s keys.dem keys.out
awk 'NR == 50001 { print "k3 again" } { print }' keys.dem > dupkey.dem
expect_fail 1 "dupkey.dem:50001: duplicate header key 'k3'" timeout "$limit" "$C" dupkey.dem

# --- issue 18, item 2: a tool that rewrites what later sections were
# computed from drops them (docs/FORMAT.md "Lineage"); readers check that
# the sections belong together ---------------------------------------------
# section_of FILE NAME: the section NAME of a text stream (its lines)
section_of() { awk -v n="$2" '/^section / { split($0, h, " "); on = (h[2] == n) } /^end_stream$/ { on = 0 } on' "$1"; }
# splice A B NAME > OUT: A with its section NAME replaced by B's (as the
# tools before issue 18 left a stream after rerunning an upstream tool)
splice() {
    section_of "$2" "$3" > splice.sec
    awk -v n="$3" -v f=splice.sec '/^section / { split($0, h, " "); if (on) on = 0; if (h[2] == n) { on = 1; while ((getline l < f) > 0) print l; next } }
        /^end_stream$/ { on = 0 } !on' "$1"
}
# drop_row FILE NAME > OUT: the last row of section NAME removed, its count lowered
drop_row() {
    awk -v n="$2" '/^section / { split($0, h, " "); if (h[2] == n) { rows = h[3]; print "section " n " " rows - 1; on = 1; k = -2; next } else on = 0 }
        on { k++; if (k == rows) next } { print }' "$1"
}
has_section() { grep -q "^section $2 " "$1"; }
P="$BIN/pack"; CE="$BIN/cement"; A="$BIN/assemble"; L="$BIN/load-step"; F="$BIN/flow"; CS="$BIN/crack-stats"
"$P" --grains 60 --seed 3 | "$CE" | "$A" | "$L" --until-post-peak 0.5 > loaded.dem
check "60-grain specimen loaded" has_section loaded.dem bond_states
# The issue's first command: cement again on a loaded stream.  Before: exit 0
# with 170 bonds against 160 springs.  Now cement drops the 7 sections
# computed from the old bonds and crack-stats finds no events.
(set -o pipefail; "$P" --grains 60 --seed 3 | "$CE" | "$A" | "$L" --until-post-peak 0.5 | "$CE" --ratio 0.35 \
    | "$F" | "$CS" --out out/) 2> repro1.err; rc=$?
check "pack|cement|assemble|load-step|cement --ratio 0.35|flow|crack-stats fails (exit $rc), crack-stats: missing section 'events'" \
    sh -c "[ $rc -eq 1 ] && grep -q \"crack-stats: stdin: missing section 'events'\" repro1.err"
"$CE" --ratio 0.35 --stats loaded.dem > recem.dem 2> recem.st
check "cement on a loaded stream: --stats dropped_sections 7" test "$(stat_of dropped_sections recem.st)" = 7
check "cement on a loaded stream: --stats names them" \
    test "$(stat_of dropped recem.st)" = "springs,skeleton,pins,events,frames,displacements,bond_states"
check "cement on a loaded stream: only grains and bonds left, 170 bonds" \
    test "$(grep '^section' recem.dem | tr '\n' ' ')" = "section grains 60 section bonds 170 "
check "cement on a loaded stream: material_*, loading*, dof_* keys gone, cement_ratio 0.35" \
    sh -c "! grep -qE '^(material_|loading|dof_)' recem.dem && grep -qx 'cement_ratio 0.35' recem.dem"
check "cement on a loaded stream: history lines kept" test "$(grep -c '^history' recem.dem)" = 5
# The second: assemble --E 50 on a loaded stream, then flow.  Before: the
# events of E = 200 under material_e 50.  Now the 4 load-step sections go.
"$A" --E 50 --stats loaded.dem 2> reas.st | "$F" > reas.dem; rc=$?
check "assemble --E 50 loaded.dem | flow: exit $rc" test "$rc" -eq 0
check "assemble --E 50 on a loaded stream: --stats dropped_sections 4" test "$(stat_of dropped_sections reas.st)" = 4
check "assemble --E 50 | flow: no events, frames, displacements, bond_states; permeability of frame 0 only" \
    sh -c "! grep -qE '^section (events|frames|displacements|bond_states) ' reas.dem && grep -qx 'section permeability 1' reas.dem"
# load-step again on a flowed stream: the permeability and pressures of the
# old frames go, the pores and conduits (of grains and bonds) stay
"$F" --pressures loaded.dem > flowed.dem
"$L" --events 3 --stats flowed.dem > reload.dem 2> reload.st
check "load-step on a flowed stream: dropped permeability,pressures" test "$(stat_of dropped reload.st)" = "permeability,pressures"
check "load-step on a flowed stream: pores and conduits kept, flow_radius_factor kept, flow_direction gone" \
    sh -c "has() { grep -q \"^section \$1 \" reload.dem; }; has pores && has conduits && grep -q '^flow_radius_factor ' reload.dem && ! grep -q '^flow_direction ' reload.dem"
# ... but what was not computed from a rewritten section stays: flow before
# assemble (no frames) keeps its sections when assemble runs
"$P" --grains 60 --seed 3 | "$CE" | "$F" | "$A" --stats > early.dem 2> early.st
check "assemble after flow on an unloaded specimen: dropped_sections 0, permeability kept" \
    sh -c "[ \"\$(awk -F'\t' '\$1==\"dropped_sections\"{print \$2}' early.st)\" = 0 ] && grep -q '^section permeability 1\$' early.dem"
"$P" --grains 60 --seed 3 | "$CE" --stats 2> d1.st | "$A" --stats 2> d2.st | "$L" --events 2 --stats 2> d3.st > /dev/null
check "the default pipeline drops nothing: dropped_sections 0 0 0" \
    test "$(stat_of dropped_sections d1.st) $(stat_of dropped_sections d2.st) $(stat_of dropped_sections d3.st)" = "0 0 0"
# Readers check that the sections agree: streams as the old tools left them.
"$P" --grains 60 --seed 3 | "$CE" --ratio 0.35 > c35.dem
splice loaded.dem c35.dem bonds | sed 's/^cement_ratio 0.25$/cement_ratio 0.35/' > stale-bonds.dem
for t in flow crack-stats; do
    case $t in crack-stats) args="--stats" ;; *) args="" ;; esac
    expect_fail 1 "section 'springs' has 160 rows, expected 170 (one per bond): it was computed from another stream (rerun assemble" \
        "$BIN/$t" $args stale-bonds.dem
done
# (load-step rebuilds the springs and says so first)
expect_fail 1 "springs/skeleton have 160/60 rows for 170 bonds and 60 grains: the stream changed after assemble (rerun assemble)" \
    "$L" --events 2 stale-bonds.dem
# the message names the file and the line of the section's first row
"$F" stale-bonds.dem 2>&1 >/dev/null | grep -qE "^flow: stale-bonds.dem:[0-9]+: section 'springs'"
check "flow: the lineage message names file and line" test $? -eq 0
drop_row loaded.dem frames > stale-frames.dem
n=$(section_of loaded.dem frames | head -1 | cut -d' ' -f3)
for t in flow crack-stats; do
    case $t in crack-stats) args="--stats" ;; *) args="" ;; esac
    expect_fail 1 "section 'displacements' has $((n * 60)) rows, expected $((n * 60 - 60)) ($((n - 1)) frames x 60 grains)" \
        "$BIN/$t" $args stale-frames.dem
done
drop_row flowed.dem bond_states > stale-states.dem
expect_fail 1 "section 'bond_states' has" "$CS" --stats stale-states.dem
drop_row flowed.dem pressures > stale-press.dem
np=$(section_of flowed.dem pores | head -1 | cut -d' ' -f3)
expect_fail 1 "section 'pressures' has $((n * np - 1)) rows, expected $((n * np)) ($n frames x $np pores)" \
    "$CS" --stats stale-press.dem
"$F" reload.dem > reflow.dem
splice reflow.dem flowed.dem permeability > stale-perm.dem
expect_fail 1 "section 'permeability' has $n rows, more than the 4 (frames, at most one row each)" \
    "$CS" --stats stale-perm.dem
# conduits over bonds that are not there (flow's sections under fewer bonds)
"$P" --grains 60 --seed 3 | "$CE" | "$F" > cf.dem
"$P" --grains 60 --seed 3 | "$CE" --ratio 0.15 > c15.dem
splice cf.dem c15.dem bonds | sed 's/^cement_ratio 0.25$/cement_ratio 0.15/' > stale-cond.dem
expect_fail 1 "but there are $(section_of c15.dem bonds | head -1 | cut -d' ' -f3) bonds: it was computed from another stream (rerun flow" \
    "$F" stale-cond.dem
