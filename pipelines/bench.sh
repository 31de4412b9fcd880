#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# make bench: every benchmark script pipelines/bench-*.sh in turn; each
# prints what it measured (tables go to results/bench/).  Benchmarks
# measure; the tests assert.  Long: run it deliberately, not in CI.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p results/bench
for b in pipelines/bench-*.sh; do
    echo "== $b"
    bash "$b"
done
