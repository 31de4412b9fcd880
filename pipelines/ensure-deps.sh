#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Install the Debian packages the suite needs if any is missing: with
# apt-get when run as root, otherwise stop with a message naming them.
set -euo pipefail
pkgs=${DEB_PACKAGES:-"libsuitesparse-dev libgsl-dev gnuplot-nox python3-meshio"}
missing=()
for p in $pkgs; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ]; then
    echo "ensure-deps: installing ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >&2
    apt-get install -y -q "${missing[@]}" >&2
else
    echo "ensure-deps: missing Debian packages: ${missing[*]}" >&2
    echo "ensure-deps: install them with: sudo apt-get install ${missing[*]}" >&2
    exit 1
fi
