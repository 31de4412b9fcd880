# SPDX-License-Identifier: GPL-2.0-or-later
# The specimen options of issue 15: pack --method rsa (random sequential
# addition: no overlaps, min gap, density reached, jamming), assemble
# --stiffness-length (Eq. 2's L: gap or centre distance) and crack-stats
# --onset-fraction (crack initiation as a fraction of the bonds cracked),
# each with its bad values.
. "$TESTS/lib.sh"
P="$BIN/pack"

# no_overlap FILE GAP: every pair of grains at least GAP apart (surface to
# surface, 1e-12 mm rounding), every grain inside the box; O(N^2) in awk,
# independent of the cell lists pack uses.  Prints the smallest gap.
no_overlap() {
    awk -F'\t' -v g="$2" '
        /^box_width /{split($0, a, " "); W=a[2]} /^box_height /{split($0, a, " "); H=a[2]}
        /^section grains /{s=1; next} /^section /{s=0}
        s && $1 ~ /^[0-9]+$/ {x[n]=$2; y[n]=$3; r[n]=$4; n++}
        END{best=1e300; bad=0
            for(i=0;i<n;i++){ if(x[i]-r[i] < -1e-12 || x[i]+r[i] > W+1e-12 || y[i]-r[i] < -1e-12 || y[i]+r[i] > H+1e-12) bad=1
                for(j=i+1;j<n;j++){ d=sqrt((x[i]-x[j])^2+(y[i]-y[j])^2)-r[i]-r[j]; if(d<best)best=d } }
            printf "%.17g\n", best; exit !(n > 1 && !bad && best >= g - 1e-12)}' "$1"
}

# ---- RSA below jamming: the target density is reached exactly, no overlaps
"$P" --method rsa --density 0.4 --seed 3 --stats >rsa.dem 2>rsa.st
check "rsa 0.4: exit 0" test $? -eq 0 -a -s rsa.dem
check "rsa 0.4: density_reached 0.4 (within 0.001)" close_rel "$(stat_of density_reached rsa.st)" 0.4 0.0025
check "rsa 0.4: not jammed, all drawn grains placed" test "$(stat_of rsa_jammed rsa.st) $(stat_of rsa_placed rsa.st)" = "0 $(stat_of rsa_drawn rsa.st)"
check "rsa 0.4: grains section holds the placed grains" grep -qx "section grains $(stat_of rsa_placed rsa.st)" rsa.dem
check "rsa 0.4: no overlaps, all inside the box (pairwise check)" no_overlap rsa.dem 0
# the relaxed packing makes grains touch; RSA leaves them apart
"$P" --density 0.4 --seed 3 --stats 2>relax.st >relax.dem
check "rsa 0.4: smallest gap larger than the relaxed packing's (grains need not touch)" \
    awk -v a="$(stat_of min_gap rsa.st)" -v b="$(stat_of min_gap relax.st)" 'BEGIN{exit !(a > 10 * b && a > 1e-6)}'
"$P" --method rsa --density 0.4 --seed 3 --stats >rsa2.dem 2>/dev/null
check "rsa: same seed, same bytes" test -s rsa.dem -a -s rsa2.dem
check "rsa: same seed, same bytes" cmp -s rsa.dem rsa2.dem
"$P" --method rsa --density 0.35 --min-gap 0.05 --seed 4 --stats >gap.dem 2>gap.st
check "rsa --min-gap 0.05: every pair at least 0.05 mm apart" no_overlap gap.dem 0.05
check "rsa --min-gap 0.05: stat min_gap >= 0.05" awk -v a="$(stat_of min_gap gap.st)" 'BEGIN{exit !(a >= 0.05)}'
"$P" --method rsa --grains 200 --density 0.3 --seed 2 --stats >ng.dem 2>ng.st
check "rsa --grains 200: 200 grains at density 0.3" test "$(stat_of grains ng.st)" = 200
check "rsa --grains 200: no overlaps" no_overlap ng.dem 0

# ---- jamming: the default density 0.64 is above RSA's jamming density
expect_fail 1 "random sequential addition jammed at areal density" "$P" --method rsa --seed 5
"$P" --method rsa --seed 5 >/dev/null 2>jam.err
reached=$(sed -n 's/.*jammed at areal density \([0-9.]*\).*/\1/p' jam.err)
check "jamming message names the target and the way out" grep -q "below the target 0.64: lower --density to at most $reached, or give --accept-jamming" jam.err
"$P" --method rsa --accept-jamming --seed 5 --stats >jam.dem 2>jam.st
check "--accept-jamming: exit 0, jammed" test $? -eq 0 -a "$(stat_of rsa_jammed jam.st)" = 1
check "--accept-jamming: density_reached is the density the error named" test -n "$reached"
check "--accept-jamming: density_reached is the density the error named" close_rel "$(stat_of density_reached jam.st)" "$reached" 1e-3
check "--accept-jamming: jammed between 0.40 and 0.56 (RSA of discs: 0.547 at infinite attempts)" \
    awk -v a="$(stat_of density_reached jam.st)" 'BEGIN{exit !(a > 0.40 && a < 0.56)}'
check "--accept-jamming: fewer grains placed than drawn" awk -v a="$(stat_of rsa_placed jam.st)" -v b="$(stat_of rsa_drawn jam.st)" 'BEGIN{exit !(a < b && a > 0)}'
check "--accept-jamming: no overlaps" no_overlap jam.dem 0
"$P" --method rsa --accept-jamming --rsa-attempts 100 --seed 5 --stats 2>few.st >/dev/null
check "fewer attempts jam earlier (--rsa-attempts 100)" awk -v a="$(stat_of density_reached few.st)" -v b="$(stat_of density_reached jam.st)" 'BEGIN{exit !(a < b)}'

# ---- pack usage errors
expect_fail 2 "bad value for --method: 'fire' is not one of relax|rsa" "$P" --method fire
expect_fail 2 "bad value for --rsa-attempts: 0 is outside" "$P" --method rsa --rsa-attempts 0
expect_fail 2 "bad value for --rsa-attempts" "$P" --method rsa --rsa-attempts x
expect_fail 2 "--accept-jamming needs --method rsa" "$P" --accept-jamming
expect_fail 2 "--rsa-attempts needs --method rsa" "$P" --rsa-attempts 10
printf '1 1 0.25\n' >one.tsv
expect_fail 2 "--from and --method rsa cannot be combined" "$P" --method rsa --from one.tsv

# ---- stiffness length: a column of two touching grains (gap 0), each
# touching the side walls, so Eq. 2 with the gap meets the l_min floor
printf '0.25 0.25 0.25\n0.25 0.75 0.25\n' >two.tsv
"$P" --from two.tsv --width 0.5 --height 1 | "$BIN/cement" >two.dem
"$BIN/assemble" two.dem >gap.asm
"$BIN/assemble" --stiffness-length centre two.dem >centre.asm
check "assemble --stiffness-length centre: exit 0" test $? -eq 0 -a -s centre.asm
# spring_of FILE BOND COLUMN(3 kn, 4 ks); bond_of FILE BOND COLUMN(4 width, 5 length)
spring_of() { awk -F'\t' -v b="$2" -v c="$3" '/^section springs /{s=1; next} /^section /{s=0} s && $1==b {print $c}' "$1"; }
bond_of() { awk -F'\t' -v b="$2" -v c="$3" '/^section bonds /{s=1; next} /^section /{s=0} s && $1==b {print $c}' "$1"; }
W=$(bond_of two.dem 0 4); L=$(bond_of two.dem 0 5)
check "the column: 7 bonds (the pair and 6 wall bonds), one spring each" grep -qx 'section springs 7' centre.asm
check "the pair's bond: gap 0, length at the floor l_min" test "$(bond_of two.dem 0 6) $L" = "0 $(awk '/^l_min /{print $2}' two.dem)"
check "default (gap): Kn = E W / l_min (paper's rule unchanged)" close_rel "$(spring_of gap.asm 0 3)" "$(awk -v w="$W" -v l="$L" 'BEGIN{printf "%.17g", 200*w/l}')" 1e-14
check "centre: Kn of the touching pair finite, = E W / d (d = 0.5 mm)" close_rel "$(spring_of centre.asm 0 3)" "$(awk -v w="$W" 'BEGIN{printf "%.17g", 200*w/0.5}')" 1e-14
check "centre: Ks = G W / d" close_rel "$(spring_of centre.asm 0 4)" "$(awk -v w="$W" 'BEGIN{printf "%.17g", 400*w/0.5}')" 1e-14
check "centre: wall bond Kn = E W / (r + gap) = E W / 0.25" close_rel "$(spring_of centre.asm 1 3)" "$(awk -v w="$(bond_of two.dem 1 4)" 'BEGIN{printf "%.17g", 200*w/0.25}')" 1e-14
check "centre: header key material_stiffness_length centre" grep -qx "material_stiffness_length centre" centre.asm
check "gap (default): no material_stiffness_length key" test "$(grep -c '^material_stiffness_length' gap.asm)" = 0
"$BIN/load-step" --events 1 centre.asm >ls.dem
check "load-step reads the key back (its springs match): exit 0" test $? -eq 0 -a -s ls.dem
sed '/^material_stiffness_length/d' centre.asm >nokey.asm
expect_fail 1 "spring of bond 0 does not match the bonds and material header" "$BIN/load-step" --events 1 nokey.asm
sed 's/^material_stiffness_length centre/material_stiffness_length middle/' centre.asm >badkey.asm
expect_fail 1 "header key material_stiffness_length is 'middle', not one of gap|centre" "$BIN/load-step" --events 1 badkey.asm
expect_fail 2 "bad value for --stiffness-length: 'middle' is not one of gap|centre" "$BIN/assemble" --stiffness-length middle two.dem
# A header value out of its range is bad data (exit 1), named by its key: the
# ranges are checked once, by the material's and the options' checks that
# assemble's own values pass too (an integer past int saturates, still out).
"$BIN/assemble" --contact --shear-softening 3 --bending 1 two.dem >opts.asm
for kv in "material_contact 2" "material_shear_softening 1001" "material_shear_softening 99999999999" \
        "material_bending -1" "material_contact_stiffness 0" "loading_ratio 0" "mechanism_tol 1"; do
    sed "s/^${kv%% *} .*/$kv/" opts.asm >range.asm
    check "header $kv: the edit is in the stream" grep -qx "$kv" range.asm
    expect_fail 1 "bad $(case $kv in material*) echo material ;; *) echo loading ;; esac) header: " "$BIN/load-step" --events 1 range.asm
    expect_fail 1 "(${kv%% *})" "$BIN/load-step" --events 1 range.asm
done
# a relaxed packing: every grain bond's Kn = E W / (centre distance), all finite
"$P" --seed 2 --width 4 --height 8 | "$BIN/cement" >spec.dem
"$BIN/assemble" --stiffness-length centre spec.dem >spec.asm
check "centre on a packing: every grain bond Kn = E W / d (1e-12), max Kn finite" awk -F'\t' '
    /^section grains /{s=1; next} /^section bonds /{s=2; next} /^section springs /{s=3; next} /^section /{s=0}
    s==1 && $1 ~ /^[0-9]+$/ {x[$1]=$2; y[$1]=$3}
    s==2 && $1 ~ /^[0-9]+$/ && $3 >= 0 {w[$1]=$4; a[$1]=$2; b[$1]=$3}
    s==3 && $1 ~ /^[0-9]+$/ && ($1 in w) {d=sqrt((x[a[$1]]-x[b[$1]])^2+(y[a[$1]]-y[b[$1]])^2); want=200*w[$1]/d; n++
        e=($3-want)/want; if(e<0)e=-e; if(e>1e-12)bad++; if($3>m)m=$3}
    END{exit !(n > 10 && !bad && m < 1e6)}' spec.asm

# ---- onset: crack initiation on the hand-made events (7 bonds; loads 6 8
# 10 9 7 5 of peak 10: load_rel 0.6 0.8 1 0.9 0.7 0.5)
CS="$BIN/crack-stats"
F="$FIXTURES/cracks_small.dem"
ini() { "$CS" --stats --onset-fraction "$1" "$F" 2>st.txt >/dev/null; echo "$(stat_of onset_initiation st.txt) $(stat_of onset_initiation_event st.txt)"; }
check "fraction 0.01 (default): 1 crack of 7 -> event 1, 0.6" test "$(ini 0.01)" = "0.6 1"
check "fraction 1/7 exactly: event 1" test "$(ini 0.142857142857142857)" = "0.6 1"
check "fraction 0.25: 1.75 cracks -> event 2, 0.8" test "$(ini 0.25)" = "0.8 2"
check "fraction 0.3: 2.1 cracks -> event 3, 1" test "$(ini 0.3)" = "1 3"
check "fraction 0.5: 3.5 cracks, reached only after the peak (event 4): empty, event -1" test "$(ini 0.5)" = " -1"
check "fraction 0.9: 6.3 cracks, never reached: empty, event -1" test "$(ini 0.9)" = " -1"
"$CS" --stats "$F" 2>def.txt
check "without the option: --stats has onset_initiation at 0.01" test "$(stat_of onset_fraction def.txt) $(stat_of onset_initiation def.txt) $(stat_of bonds def.txt)" = "0.01 0.6 7"
check "crack damage: largest volumetric strain up to the peak is at the peak (event 3)" test "$(stat_of onset_damage def.txt) $(stat_of onset_damage_event def.txt)" = "1 3"
awk -F'\t' -v OFS='\t' '/^section events/{s=1} /^section frames/{s=0} s && $1==2 {$7=0.0012} {print}' "$F" >vol.dem
"$CS" --stats vol.dem 2>vol.txt
check "crack damage: volumetric reversal at event 2 -> 0.8" test "$(stat_of onset_damage vol.txt) $(stat_of onset_damage_event vol.txt)" = "0.8 2"
"$CS" --out plain "$F"
"$CS" --out with --onset-fraction 0.25 "$F"
"$CS" --out with5 --onset-fraction 0.5 "$F"
check "with --onset-fraction 0.5: summary.tsv onset_initiation empty (after the peak)" test "$(awk -F'\t' '$1=="onset_initiation"{print "[" $2 "]"}' with5/summary.tsv)" = "[]"
check "without --onset-fraction: summary.tsv and curve.tsv as before (no onset keys, no column)" \
    test "$(grep -c onset_initiation plain/summary.tsv) $(head -1 plain/curve.tsv | grep -c crack_fraction)" = "0 0"
check "with --onset-fraction: summary.tsv holds onset_initiation" test "$(awk -F'\t' '$1=="onset_initiation"{print $2}' with/summary.tsv)" = 0.8
check "with --onset-fraction: curve.tsv crack_fraction = cracks / 7" test "$(awk -F'\t' 'NR>1{printf "%s ", $17}' with/curve.tsv)" = "0 0.142857143 0.285714286 0.428571429 0.571428571 0.714285714 0.857142857 "
check "with --onset-fraction: the other tables unchanged" cmp -s plain/rose.tsv with/rose.tsv
for bad in 0 -0.1 1.5 x 1e-10; do
    expect_fail 2 "bad value for --onset-fraction" "$CS" --stats --onset-fraction "$bad" "$F"
done
