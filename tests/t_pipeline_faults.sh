# SPDX-License-Identifier: GPL-2.0-or-later
# Faults in pipelines: a tool that dies mid-pipeline fails the make target
# and leaves no partial result; every tool fails with a message (exit 1)
# on a full disk (/dev/full), a closed pipe, a closed stdout, or a file
# size limit; an experiment interrupted mid-run reruns cleanly with make
# and gives byte-identical results.  The experiment is the real biaxial
# rule of pipelines/experiments.mk on a 10-grain specimen.
. "$TESTS/lib.sh"
here=$(pwd)
# make on the project's Makefile with the experiment on a small specimen;
# -o keeps make from relinking the tools in BIN (stand-ins are not built).
mk() { # mk BINDIR RESULTS TARGET...
    local b=$1 r=$2; shift 2
    local olds=()
    for t in pack cement assemble load-step flow crack-stats; do olds+=(-o "$b/$t"); done
    # (a make of its own: not a sub-make of `make test`'s jobserver)
    env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL \
    make -s --no-print-directory -C "$ROOT" BIN="$b" RESULTS="$r" SEEDS=1 \
        PACK_OPTS="--grains 10" "${olds[@]}" "$@"
}
target=biaxial/seed-1/curve.tsv
readable() { "$BIN/dem-cat" "$1" > /dev/null 2>&1; }
finished="cemented.dem assembled.dem loaded.dem flowed.dem curve.tsv"

# A clean run with the real tools is the reference.  Runs to compare with
# it use the same RESULTS path (exp/, moved aside afterwards): the
# streams' history lines name their input files.
mk "$BIN" "$here/exp" "$here/exp/$target" > ref.log 2>&1
check "reference experiment runs" test -s "exp/$target" -a -s exp/biaxial/seed-1/flowed.dem
mv exp ref

# --- a tool that dies mid-pipeline ------------------------------------------
# Stand-in BIN folders: every tool is the real one except TOOL, which
# writes its first 300 bytes of output and then dies (SIGKILL).
stub_bin() { # stub_bin DIR TOOL
    mkdir -p "$1"
    for t in pack cement assemble load-step flow crack-stats dem-cat; do ln -sf "$BIN/$t" "$1/$t"; done
    rm -f "$1/$2"
    printf '#!/bin/bash\n"%s/%s" "$@" | head -c 300\nkill -KILL $$\n' "$BIN" "$2" > "$1/$2"
    chmod +x "$1/$2"
}
# the step each tool makes, and what it leaves complete before it
declare -A step=([pack]=cemented.dem [cement]=cemented.dem [assemble]=assembled.dem
                 [load-step]=loaded.dem [flow]=flowed.dem)
for tool in pack cement assemble load-step flow; do
    stub_bin "stub-$tool" "$tool"
    r="$here/run-$tool"
    mk "$here/stub-$tool" "$r" "$r/$target" > "run-$tool.log" 2>&1; rc=$?
    check "$tool killed mid-output: make fails (exit $rc)" test "$rc" -ne 0
    check "$tool killed: no ${step[$tool]} left behind" test ! -e "$r/biaxial/seed-1/${step[$tool]}"
    check "$tool killed: no curve.tsv" test ! -e "$r/$target"
    # what was made before the failure is complete and readable
    for f in $finished; do
        [ "$f" = "${step[$tool]}" ] && break
        [ "${f##*.}" = dem ] || continue
        check "$tool killed: earlier $f is complete" readable "$r/biaxial/seed-1/$f"
    done
done 2>/dev/null
# crack-stats killed by a file size limit in the middle of its tables:
# no curve.tsv (the target, written last) and no table under its final name
# that is not complete (each is written as NAME.tmp, then renamed).
mkdir -p stub-cs; for t in pack cement assemble load-step flow; do ln -sf "$BIN/$t" "stub-cs/$t"; done
printf '#!/bin/bash\nulimit -f 2\nexec "%s/crack-stats" "$@"\n' "$BIN" > stub-cs/crack-stats; chmod +x stub-cs/crack-stats
mk "$here/stub-cs" "$here/run-cs" "$here/run-cs/$target" > run-cs.log 2>&1; rc=$?
check "crack-stats killed by SIGXFSZ: make fails (exit $rc)" test "$rc" -ne 0
check "crack-stats killed: no curve.tsv" test ! -e "run-cs/$target"
for t in run-cs/biaxial/seed-1/*.tsv; do
    [ -e "$t" ] || continue
    check "crack-stats killed: $(basename "$t") left is complete" cmp -s "$t" "ref/biaxial/seed-1/$(basename "$t")"
done
# ... and the same with the real tools afterwards completes it, identically
mk "$BIN" "$here/run-cs" "$here/run-cs/$target" > rerun-cs.log 2>&1
check "rerun after the crack-stats failure completes" test -s "run-cs/$target"
check "rerun after the crack-stats failure: curve.tsv identical to a clean run" cmp -s "run-cs/$target" "ref/$target"
check "rerun after the crack-stats failure: no .tmp tables left" test -z "$(ls run-cs/biaxial/seed-1/ | grep '\.tmp$')"

# --- a full disk, a closed pipe, a closed stdout, a file size limit --------
"$BIN/pack" --grains 10 --seed 3 > p.dem
cp ref/biaxial/seed-1/cemented.dem c.dem; cp ref/biaxial/seed-1/assembled.dem a.dem
cp ref/biaxial/seed-1/loaded.dem l.dem; cp ref/biaxial/seed-1/flowed.dem f.dem
cmds=("pack --grains 10 --seed 3" "pack --from p.tsv --width 20 --height 20" "cement p.dem"
      "assemble c.dem" "load-step --until-post-peak 0.5 a.dem" "flow l.dem"
      "crack-stats --pass f.dem" "dem-cat f.dem")
printf '1\t1\t0.3\n3\t1\t0.3\n' > p.tsv
for c in "${cmds[@]}"; do
    read -r -a argv <<< "$c"
    # /dev/full: every write fails with ENOSPC
    "$BIN/${argv[0]}" "${argv[@]:1}" > /dev/full 2> e.txt; rc=$?
    [ "$rc" -eq 1 ] && grep -q "error writing standard output: No space left on device" e.txt \
        && ok "${argv[0]} > /dev/full: exit 1 and the message" || notok "${argv[0]} > /dev/full: exit $rc, $(head -c 200 e.txt)"
    # a pipe whose reader has gone (`| head`): EPIPE is not an error (issue 18,
    # item 4): the exit status and stderr of a run into /dev/null, no
    # "Broken pipe" (SIGPIPE is ignored by the tools)
    "$BIN/${argv[0]}" "${argv[@]:1}" > /dev/null 2> e0.txt; rc0=$?
    "$PYTHON" -c '
import os, subprocess, sys
r, w = os.pipe(); os.close(r)
p = subprocess.run(sys.argv[1:], stdout=w, stderr=subprocess.PIPE)
sys.stderr.write(p.stderr.decode()); sys.exit(p.returncode)' "$BIN/${argv[0]}" "${argv[@]:1}" 2> e.txt; rc=$?
    [ "$rc" -eq "$rc0" ] && cmp -s e.txt e0.txt \
        && ok "${argv[0]} into a closed pipe: exit $rc as into /dev/null, the same stderr" \
        || notok "${argv[0]} into a closed pipe: exit $rc (into /dev/null: $rc0), $(head -c 200 e.txt)"
    # stdout closed altogether
    "$BIN/${argv[0]}" "${argv[@]:1}" >&- 2> e.txt; rc=$?
    [ "$rc" -eq 1 ] && grep -q "error writing standard output" e.txt \
        && ok "${argv[0]} with stdout closed: exit 1 and the message" || notok "${argv[0]} with stdout closed: exit $rc, $(head -c 200 e.txt)"
done
# a file size limit with SIGXFSZ ignored: EFBIG, reported (the stream and the tables)
# (stderr goes through a pipe: the limit applies to every file the tool writes)
(trap '' XFSZ; ulimit -f 1; exec "$BIN/flow" l.dem > big.dem) 2>&1 | cat > e.txt; rc=${PIPESTATUS[0]}
[ "$rc" -eq 1 ] && grep -q "error writing standard output: File too large" e.txt \
    && ok "flow over a file size limit: exit 1 and the message" || notok "flow over a file size limit: exit $rc, $(head -c 200 e.txt)"
(trap '' XFSZ; ulimit -f 1; exec "$BIN/crack-stats" --out tables f.dem) 2>&1 | cat > e.txt; rc=${PIPESTATUS[0]}
[ "$rc" -eq 1 ] && grep -q "crack-stats: error writing tables/.*: File too large" e.txt \
    && ok "crack-stats --out over a file size limit: exit 1 and the message" || notok "crack-stats --out over a file size limit: exit $rc, $(head -c 200 e.txt)"
check "crack-stats --out over a file size limit: no curve.tsv" test ! -e tables/curve.tsv
check "crack-stats --out over a file size limit: no half-written table (.tmp) left" test -z "$(find tables -name '*.tmp' 2>/dev/null)"

# --- an interrupted experiment reruns cleanly ---------------------------------
# make is started in its own process group and interrupted (SIGTERM, as a
# batch system or a killed session does; SIGINT is ignored by background
# jobs of a script) while load-step runs; make deletes the target it was
# making.  The rerun must complete and match the clean run.
r="$here/exp"
mkdir -p slow; for t in pack cement assemble flow crack-stats; do ln -sf "$BIN/$t" "slow/$t"; done
printf '#!/bin/bash\nsleep 5\nexec "%s/load-step" "$@"\n' "$BIN" > slow/load-step; chmod +x slow/load-step
setsid bash -c "$(declare -f mk); mk '$here/slow' '$r' '$r/$target'" > intr.log 2>&1 &
pid=$!
for i in $(seq 1 500); do [ -e "$r/biaxial/seed-1/loaded.dem" ] && break; sleep 0.01; done
sleep 0.2
kill -TERM -- -"$pid" 2>/dev/null; wait "$pid"; rc=$?
# the bash around make dies at once; make itself may still be deleting its
# target: wait until no process of the group is left (at most 10 s)
for i in $(seq 1 200); do kill -0 -- -"$pid" 2>/dev/null || break; sleep 0.05; done
check "interrupted make exits non-zero (exit $rc)" test "$rc" -ne 0
check "interrupted make deleted the stream it was making" test ! -e "$r/biaxial/seed-1/loaded.dem"
check "interrupted make left no curve.tsv" test ! -e "$r/$target"
mk "$BIN" "$r" "$r/$target" > rerun.log 2>&1; rc=$?
check "rerun after the interruption succeeds (exit $rc)" test "$rc" -eq 0
for f in $finished; do
    check "rerun after the interruption: $f byte-identical to the clean run" cmp -s "$r/biaxial/seed-1/$f" "ref/biaxial/seed-1/$f"
done
mk "$BIN" "$r" -q "$r/$target" > again.log 2>&1; rc=$?
check "then everything is up to date (make -q exits 0, got $rc)" test "$rc" -eq 0
