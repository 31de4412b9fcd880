# SPDX-License-Identifier: GPL-2.0-or-later
# The restoration's solver object (lib/solver.[ch]; docs/MODEL-large.md,
# "Equilibrium on the deformed geometry"): every knob is a load-step
# option (--solver-*) with its range, refused with exit 2, a message and
# empty stdout when bad or given without --geometry updated; a knob that
# differs from its default is a header key of the output and one at its
# default writes none; every restoration ends with a reason, counted in
# --stats (restore_converged + relaxed + accepted + failed) with the last
# reason (restore_reason); a knob changes what the solver does (a plain
# restoration of at most 1 iteration makes every restoration an
# instability event).
. "$TESTS/lib.sh"
stat_of() { awk -F'\t' -v k="$1" '$1 == k { print $2 }' "$2"; }

"$BIN/pack" --grains 120 --seed 4 | "$BIN/cement" |
    "$BIN/assemble" --model frictional --loading confined --confinement 3 >a.dem

# 1. the options: in --help with their defaults, and their ranges
"$BIN/load-step" --help >help.txt
check "load-step --help lists the 28 knobs of the restoration" \
    test "$(grep -c -- '--solver-' help.txt)" -eq 28
check "--solver-accept's default is in --help (1e-5)" grep -q -- '--solver-accept X.*\[default 1e-5\]' help.txt
expect_fail 2 "solver-accept" "$BIN/load-step" --geometry updated --solver-accept 2 a.dem
expect_fail 2 "solver-max-iter" "$BIN/load-step" --geometry updated --solver-max-iter 0 a.dem
expect_fail 2 "solver-relax-damping" "$BIN/load-step" --geometry updated --solver-relax-damping 1 a.dem
expect_fail 2 "solver-step-fraction" "$BIN/load-step" --geometry updated --solver-step-fraction -1 a.dem
expect_fail 2 "solver-relax-stall" "$BIN/load-step" --geometry updated --solver-relax-stall x a.dem
check "--solver-unbalanced's default is in --help (1e-5)" grep -q -- '--solver-unbalanced X.*\[default 1e-5\]' help.txt
expect_fail 2 "need --geometry updated" "$BIN/load-step" --solver-accept 1e-6 a.dem

# 2. header keys only where a knob is not its default
run() { "$BIN/load-step" --geometry updated --control displacement --events 12 "$@" a.dem; }
run --stats=d.stats >d.dem
run --solver-accept 1e-5 >d2.dem
run --solver-accept 1e-6 --solver-relax-rounds 5 --stats=c.stats >c.dem
check "no solver_* key at the defaults" test "$(grep -c '^solver_' d.dem)" -eq 0
check "no solver_* key for a knob given at its default" test "$(grep -c '^solver_' d2.dem)" -eq 0
check "solver_accept and solver_relax_rounds written when given" \
    test "$(grep -E '^solver_(accept|relax_rounds) ' c.dem | cut -d' ' -f1 | sort | tr '\n' ' ')" = "solver_accept solver_relax_rounds "
check "... with their values" test "$(awk '$1 == "solver_relax_rounds" { print $2 }' c.dem)" = 5

# 3. the convergence reasons
n=0
for r in converged relaxed accepted failed; do
    v=$(stat_of restore_$r d.stats)
    check "stats restore_$r is a count ($v)" test "$v" -ge 0
    n=$((n + v))
done
check "restorations counted ($n >= the 12 events' settles)" test "$n" -ge 12
check "restore_reason names a reason ($(stat_of restore_reason d.stats))" \
    grep -qxE 'converged|relaxed|accepted|failed' <(stat_of restore_reason d.stats)

# 4. a knob changes the solver: with --solver-plain-iter 1 a restoration
# that takes more than one iteration is an instability event
run --solver-plain-iter 1 --stats=p.stats >p.dem
check "--solver-plain-iter 1: more instability events ($(stat_of instability_events p.stats) > $(stat_of instability_events d.stats))" \
    test "$(stat_of instability_events p.stats)" -gt "$(stat_of instability_events d.stats)"
check "--solver-plain-iter 1: the header says so" grep -qx 'solver_plain_iter 1' p.dem

# 5. --solver-capped-refresh 0: a step the cap limited asks no fresh tangent
# and contacts are looked for by distance.  On compare-engine's 150-grain
# specimen to 2 % (capped steps past the peak) it factors far less (measured
# 123 Cholesky factorizations against 755), and every restoration still ends
# at the tolerance, with the contacts found (no pair by 0.05 r).
"$BIN/pack" --grains 150 --seed 7 | "$BIN/cement" |
    "$BIN/assemble" --model frictional --loading confined --confinement 3 >b.dem
for c in 1 0; do
    "$BIN/load-step" --geometry updated --control displacement --until-strain 0.02 \
        --solver-capped-refresh $c --stats=cr$c.stats b.dem >cr$c.dem 2>cr$c.err
    echo $? >cr$c.rc
done
check "--solver-capped-refresh 0 and 1 both reach 2 % (exit $(cat cr1.rc), $(cat cr0.rc))" \
    test "$(cat cr1.rc)" = 0 -a "$(cat cr0.rc)" = 0
check "--solver-capped-refresh 0: fewer than half the factorizations ($(stat_of refactorizations cr0.stats) against $(stat_of refactorizations cr1.stats))" \
    test "$((2 * $(stat_of refactorizations cr0.stats)))" -lt "$(stat_of refactorizations cr1.stats)"
check "--solver-capped-refresh 0: every restoration at --residual-tol ($(stat_of max_equilibrium_residual cr0.stats))" \
    awk -v r="$(stat_of max_equilibrium_residual cr0.stats)" 'BEGIN { exit !(r <= 1e-10) }'
check "--solver-capped-refresh 0: no pair overlaps by 0.05 r ($(stat_of max_overlap_ratio cr0.stats))" \
    awk -v r="$(stat_of max_overlap_ratio cr0.stats)" 'BEGIN { exit !(r < 0.05) }'
check "--solver-capped-refresh 0: the header says so, the default writes no key" \
    test "$(grep -c '^solver_capped_refresh 0$' cr0.dem)" = 1 -a "$(grep -c '^solver_capped_refresh' cr1.dem)" = 0
expect_fail 2 "solver-capped-refresh" "$BIN/load-step" --geometry updated --solver-capped-refresh 2 a.dem
