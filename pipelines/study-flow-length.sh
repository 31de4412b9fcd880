#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# k against the flow length at a fixed width: random
# packings (pack defaults: 0.4-0.6 mm discs, density 0.64), width W fixed,
# heights H; undeformed k_yy (flow along H) and k_xx (across, along W) per
# seed.  Usage: pipelines/study-flow-length.sh [SEEDS] [W] [H...]
# Writes TSV: width height seed kyy kxx anisotropy (k in mm^2).
set -euo pipefail
BIN=${BIN:-bin}
nseed=${1:-8}; W=${2:-10}; shift 2 2>/dev/null || shift $#
heights=${*:-5 10 20 40}
printf 'width\theight\tseed\tkyy\tkxx\tanisotropy\n'
for H in $heights; do
    for s in $(seq 1 "$nseed"); do
        "$BIN/pack" --seed "$s" --width "$W" --height "$H" | "$BIN/cement" |
            "$BIN/flow" --stats 2>&1 >/dev/null |
            awk -F'\t' -v W="$W" -v H="$H" -v s="$s" '{v[$1]=$2}
                END{printf "%s\t%s\t%s\t%s\t%s\t%s\n", W, H, s, v["kyy"], v["kxx"], v["anisotropy"]}'
    done
done
