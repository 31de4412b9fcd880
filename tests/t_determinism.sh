# SPDX-License-Identifier: GPL-2.0-or-later
# Determinism: the same command gives byte-identical output on every run,
# for every tool (streams and crack-stats' tables), whatever the number of
# BLAS/OpenMP threads; and the text and binary encodings of an input give
# the same results (the outputs converted with dem-cat are byte-identical,
# and crack-stats' tables are identical).
. "$TESTS/lib.sh"
# run3 NAME CMD...: run CMD three times (stdout to NAME.1..3, stderr kept
# apart: --stats timings are allowed to differ) and compare
run3() {
    local name=$1; shift
    for k in 1 2 3; do "$@" > "$name.$k" 2> "$name.err.$k"; done
    check "$name: three runs byte-identical ($(wc -c < "$name.1") bytes)" \
        sh -c "test -s '$name.1' && cmp -s '$name.1' '$name.2' && cmp -s '$name.1' '$name.3'"
}
run3 pack "$BIN/pack" --grains 10 --seed 3
cp pack.1 p.dem
run3 pack-lognormal "$BIN/pack" --grains 30 --seed 7 --distribution lognormal --format binary
run3 cement "$BIN/cement" p.dem
cp cement.1 c.dem
run3 assemble "$BIN/assemble" c.dem
cp assemble.1 a.dem
"$BIN/load-step" --until-post-peak 0.5 a.dem > l.dem 2>/dev/null
run3 load-step sh -c "\"$BIN/load-step\" --until-post-peak 0.5 a.dem; true"
check "load-step output is the loaded stream" cmp -s load-step.1 l.dem
run3 load-step-exact sh -c "\"$BIN/load-step\" --exact --frames-every 2 a.dem; true"
run3 flow "$BIN/flow" l.dem
cp flow.1 f.dem
run3 flow-pcg "$BIN/flow" --solver pcg l.dem
run3 crack-stats "$BIN/crack-stats" --pass f.dem
run3 dem-cat "$BIN/dem-cat" --format binary f.dem
# --stats lines other than timings are the same on every run
for t in pack cement assemble flow; do
    check "$t --stats: the same numbers on every run (timings aside)" sh -c \
        "grep -v seconds $t.err.1 > s1; grep -v seconds $t.err.2 > s2; cmp -s s1 s2"
done
# crack-stats tables: every file byte-identical across runs
for k in 1 2; do "$BIN/crack-stats" --out "tables$k" --specimen-at 0,peak,last f.dem 2>/dev/null; done
check "crack-stats --out: the same files twice ($(ls tables1 | wc -l) tables)" \
    sh -c 'test "$(ls tables1 | wc -l)" -gt 5 && diff -r tables1 tables2 > /dev/null'

# --- independent of the number of threads (CHOLMOD, BLAS, OpenMP) -------------
for t in "load-step --until-post-peak 0.5 a.dem" "flow l.dem" "assemble c.dem"; do
    read -r -a argv <<< "$t"
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$BIN/${argv[0]}" "${argv[@]:1}" > th1 2>/dev/null
    OMP_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2 "$BIN/${argv[0]}" "${argv[@]:1}" > th2 2>/dev/null
    check "${argv[0]}: 1 and 2 threads give the same bytes" sh -c 'test -s th1 && cmp -s th1 th2'
done

# --- text and binary inputs give the same results -----------------------------
# Tools read stdin here, so the history lines (which name the arguments)
# are the same for both encodings; --format text makes both outputs text.
for x in p c a l f; do "$BIN/dem-cat" --format binary $x.dem > $x.bin; done
same_enc() { # same_enc NAME INPUT_STEM TOOL ARGS...
    local name=$1 in=$2; shift 2
    "$@" --format text < "$in.dem" > "$name.from-text" 2>/dev/null
    "$@" --format text < "$in.bin" > "$name.from-binary" 2>/dev/null
    check "$name: text and binary input give the same output" \
        sh -c "test -s '$name.from-text' && cmp -s '$name.from-text' '$name.from-binary'"
}
same_enc cement p "$BIN/cement"
same_enc assemble c "$BIN/assemble"
same_enc load-step a "$BIN/load-step" --until-post-peak 0.5
same_enc flow l "$BIN/flow"
same_enc crack-stats f "$BIN/crack-stats" --pass
# binary output converted to text is the text output
"$BIN/flow" --format binary < l.dem > fb.bin 2>/dev/null
"$BIN/flow" --format text < l.dem > ft.dem 2>/dev/null
"$BIN/dem-cat" --format text fb.bin > fb.dem
# (all but the last history line, which names --format)
check "flow: binary output through dem-cat equals the text output" \
    sh -c 'diff fb.dem ft.dem | grep "^[<>]" | grep -qv "^[<>] history flow" && exit 1; test -s fb.dem'

"$BIN/pack" --grains 10 --seed 3 --format binary | "$BIN/dem-cat" --format text > pb.dem
check "pack: binary output through dem-cat equals the text output" \
    sh -c 'diff pb.dem p.dem | grep "^[<>]" | grep -qv "^[<>] history pack" && exit 1; test "$(diff pb.dem p.dem | grep -c "^[<>]")" -eq 2' 
# crack-stats' numeric tables from either encoding
"$BIN/crack-stats" --out tt --specimen-at 0,peak,last < f.dem 2>/dev/null
"$BIN/crack-stats" --out tb --specimen-at 0,peak,last < f.bin 2>/dev/null
check "crack-stats: every table identical from text and binary input ($(ls tt | wc -l) tables)" \
    sh -c 'test "$(ls tt | wc -l)" -gt 5 && diff -r tt tb > /dev/null'
# the whole chain in binary gives the text chain's numbers
"$BIN/pack" --grains 10 --seed 3 --format binary | "$BIN/cement" | "$BIN/assemble" > ab.bin
"$BIN/load-step" --until-post-peak 0.5 ab.bin > lb.bin 2>/dev/null
"$BIN/flow" lb.bin > fbin.bin 2>/dev/null
for sec in grains bonds springs events frames displacements permeability; do
    "$BIN/dem-cat" --section $sec fbin.bin > s-bin.tsv 2>/dev/null
    "$BIN/dem-cat" --section $sec f.dem > s-txt.tsv 2>/dev/null
    check "binary chain: section $sec identical to the text chain's" sh -c 'test -s s-txt.tsv && cmp -s s-bin.tsv s-txt.tsv'
done
