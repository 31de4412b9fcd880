#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# What make says of a load-step run that ended with exit status RC while
# its events are kept (the stream holds every event so far), and whether
# the step goes on:
#   3  the specimen can no longer carry load: "specimen collapsed";
#   5  the solver did not restore equilibrium: the run stopped short of
#      its stop rule; "stopped at E of U: equilibrium not restored" (E the
#      last event's axial strain, U --until-strain, from load-step's stats;
#      "stopped in the confining stage" when the held confinement was still
#      settling, before any axial strain),
#      also written to SEED_DIR/stopped.txt for REPORT.md (with STATS:
#      the run whose tables the report reads);
#   anything else: the step fails with RC.
# Usage: kept.sh RC WHERE [STATS]   (WHERE: the target or its folder)
rc=$1 where=$2 stats=${3:-}
dir=$where
[ -d "$dir" ] || dir=$(dirname "$where")
stat() { [ -n "$stats" ] && [ -f "$stats" ] && awk -F'\t' -v k="$1" '$1 == k { print $2 }' "$stats"; }
pct() { awk -v x="$1" 'BEGIN { printf "%.3g %%", 100 * x }'; }
case $rc in
3) echo "$where: specimen collapsed (exit 3), events kept" >&2 ;;
5)
    s=$(stat stopped_at_axial_strain) u=$(stat until_strain) g=$(stat stopped_in_stage)
    msg="stopped short: equilibrium not restored"
    if [ "$g" = confining ]; then
        msg="stopped in the confining stage, before the axial stage${u:+ (to $(pct "$u"))}: equilibrium not restored"
    elif [ -n "$s" ]; then
        msg="stopped at $(pct "$s")${u:+ of $(pct "$u")}: equilibrium not restored"
    fi
    echo "$where: $msg (exit 5), events kept" >&2
    [ -n "$stats" ] && echo "$msg" >"$dir/stopped.txt" ;;
*) exit "$rc" ;;
esac
