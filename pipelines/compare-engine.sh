#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The event engine against another build of it: 23 load-step cases (every
# loading, both models, --check, --exact, --batch-tol, --contact, --bending,
# three stress paths, the updated geometry under force and displacement
# control with rigid platens and with the laboratory's boundaries, frames
# at a cadence and --frames-at with stiffness) on 150-300 grains, each
# stream, stderr, exit status and the non-timing --stats compared with cmp.
# Prints same/DIFF per case and a count; exits 1 if any differ.
#   bash pipelines/compare-engine.sh BASE_BIN NEW_BIN
set -u
[ $# -eq 2 ] || { echo "usage: $0 BASE_BIN NEW_BIN" >&2; exit 2; }
base=$(cd "$1" && pwd) new=$(cd "$2" && pwd)
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT; cd "$T"
printf 'kind\tuntil\ttarget\nhold\t1\t1\naxial\tfailures\t5\nlateral\tnone\t-\n' >p1.tsv
printf 'kind\tuntil\ttarget\nhydrostatic\tstress\t1.5\naxial\tnone\t-\n' >p2.tsv
bad=0; n=0
run() { # name, assemble opts, load-step opts, grains
  local name=$1 aop=$2 lop=$3 g=${4:-150} seed=${5:-7}
  $base/pack --grains $g --seed $seed | $base/cement | $base/assemble $aop > a.dem 2>/dev/null || { echo "SKIP $name (assemble)"; return; }
  mkdir -p B N; (cd B && $base/load-step $lop --stats=s.stats ../a.dem > ../b.dem 2>../b.err); rb=$?
  (cd N && $new/load-step $lop --stats=s.stats ../a.dem > ../n.dem 2>../n.err); rn=$?
  mv B/s.stats b.stats; mv N/s.stats n.stats
  n=$((n+1))
  if [ $rb != $rn ] || ! cmp -s b.dem n.dem || ! cmp -s <(grep -Ev '^(seconds|t_)' b.stats) <(grep -Ev '^(seconds|t_)' n.stats) || ! cmp -s b.err n.err; then
     echo "DIFF $name rc $rb/$rn"; diff <(grep -Ev '^(seconds|t_)' b.stats) <(grep -Ev '^(seconds|t_)' n.stats) | head -5; diff b.err n.err | head -4; bad=$((bad+1))
  else echo "same $name rc $rb ($(grep -c . b.dem) lines)"; fi
}
run default "" "--events 80"
run default-s3 "" "--events 200" 300 3
run check "" "--events 50 --check"
run exact "" "--events 30 --exact"
run batch "" "--events 60 --batch-tol 0.05"
run contact "--contact" "--events 100 --until-post-peak 0.5"
run frict "--model frictional" "--events 60"
run frict-check "--model frictional" "--events 40 --check"
run bending "--bending 1" "--events 50"
run uniax-lat "--loading uniaxial-lateral" "--events 50"
run uniax-ax "--loading uniaxial-axial" "--events 50"
run hydro "--loading hydrostatic" "--events 50"
run confined "--loading confined --confinement 1" "--events 80"
run confined-check "--loading confined --confinement 1" "--events 60 --check"
run confined-contact "--loading confined --confinement 2 --contact" "--events 80"
run path1 "--loading biaxial" "--path $T/p1.tsv --events 80"
run path2 "--loading biaxial" "--path $T/p2.tsv --events 80"
run path2-conf "--loading biaxial" "--path $T/p2.tsv --events 80 --until-post-peak 0.9"
run upd-force "--model frictional" "--geometry updated --events 30"
run upd-conf-disp "--model frictional --loading confined --confinement 3" "--geometry updated --control displacement --events 40"
run upd-paper "--loading confined --confinement 1" "--geometry updated --control displacement --events 30"
run upd-lab "--model frictional --loading confined --confinement 3 --sides membrane --platen-friction 0.5" "--geometry updated --control displacement --events 40"
run frames "" "--events 60 --frames-every 7 --frames-at 0.5,post:0.8 --frame-bonds stiffness"
echo "$n cases, $bad differ"
[ "$bad" -eq 0 ]
