#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Expand a seed list for make: "1 2 3", "1-8", "1-3 10 20-22" -> one seed per word.
set -euo pipefail
for w in $1; do
    if [[ $w =~ ^([0-9]+)-([0-9]+)$ ]]; then
        seq "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
    elif [[ $w =~ ^[0-9]+$ ]]; then
        echo "$w"
    else
        echo "seeds.sh: '$w' is not a seed or a range A-B" >&2
        exit 2
    fi
done | tr '\n' ' '
