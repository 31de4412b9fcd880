# SPDX-License-Identifier: GPL-2.0-or-later
# Helper functions of the figure scripts, loaded first (before the
# terminal is chosen, so a script can size itself from the data).
# a value from a crack-stats folder: summary.tsv key, specimen_index.tsv column
summary_value(dir, key) = system(sprintf("awk -F'\t' -v k='%s' '$1==k{print $2; exit}' '%s/summary.tsv'", key, dir))
specimen_field(dir, name, col) = system(sprintf("awk -F'\t' -v t='%s' '$1==t{print $%d; exit}' '%s/specimen_index.tsv'", name, col, dir))
