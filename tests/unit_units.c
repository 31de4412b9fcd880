/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The units mapping (lib/units.c): dimensionless -> physical ->
 * dimensionless returns the same double exactly, in memory and through a
 * table printed with UNITS_DIGITS digits, for awkward factors; the values
 * against hand conversions; the units file reader's errors. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "unit.h"
#include "units.h"

/* splitmix64: a fixed sequence of doubles over many binades */
static uint64_t rng = 0x9e3779b97f4a7c15ULL;
static double next_double(void)
{
    uint64_t z = (rng += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    double m = (double)(z >> 11) / 9007199254740992.0; /* [0, 1) */
    int e = (int)(z % 40) - 20;
    return ldexp(1 + m, e);
}

static int text_trip(long double y, long double *back)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%.*Lg", UNITS_DIGITS, y);
    *back = strtold(buf, NULL);
    return 1;
}

/* long double arithmetic as the hardware does it (64-bit significand), not
 * as valgrind's x87 emulation does it (53 bits: the exactness cannot hold) */
static int extended_arithmetic(void)
{
    volatile long double one = 1, tiny = DBL_EPSILON / 4;
    return one + tiny != one;
}

int main(void)
{
    dem_units u;
    units_defaults(&u);
    CHECK(u.stiffness_unit_gpa == 1 && u.length_unit_mm == 1 && u.layer_thickness_mm == 0,
          "defaults: 1 GPa, 1 mm, layer = flow's default");
    /* hand values: 3.5 model units at 1 GPa = 3500 MPa; 1 mm^2 = 1e-6 m^2 = 1.01325e9 mD */
    CHECK_REL((double)units_stress_to_mpa(&u, 3.5), 3500.0, 1e-15, "stress to MPa");
    CHECK_REL((double)units_modulus_to_gpa(&u, 2400), 2400.0, 1e-15, "modulus to GPa");
    CHECK_REL((double)units_perm_to_m2(&u, 1), 1e-6, 1e-15, "1 mm^2 = 1e-6 m^2");
    CHECK_REL((double)units_perm_to_md(&u, 1), 1e-6 / 9.869233e-16, 1e-15, "1 mm^2 in mD");
    u.length_unit_mm = 0.5;
    CHECK_REL((double)units_perm_to_m2(&u, 1), 0.25e-6, 1e-15, "k scales with length^2");

    const double factors[][2] = {{1, 1},       {0.7, 1},    {3.3, 0.37},
                                 {1.7e-3, 13}, {0.0117, 2.9}, {123.456, 0.001}};
    long bad_mem = 0, bad_text = 0, n = 0;
    for (size_t f = 0; f < sizeof factors / sizeof factors[0]; f++) {
        u.stiffness_unit_gpa = factors[f][0];
        u.length_unit_mm = factors[f][1];
        for (int i = 0; i < 100000; i++, n++) {
            double x = next_double();
            long double y, t;
            y = units_stress_to_mpa(&u, x);
            bad_mem += units_stress_from_mpa(&u, y) != x;
            text_trip(y, &t);
            bad_text += units_stress_from_mpa(&u, t) != x;
            y = units_modulus_to_gpa(&u, x);
            bad_mem += units_modulus_from_gpa(&u, y) != x;
            text_trip(y, &t);
            bad_text += units_modulus_from_gpa(&u, t) != x;
            y = units_perm_to_md(&u, x);
            bad_mem += units_perm_from_md(&u, y) != x;
            text_trip(y, &t);
            bad_text += units_perm_from_md(&u, t) != x;
            y = units_length_to_mm(&u, x);
            bad_mem += units_length_from_mm(&u, y) != x;
            text_trip(y, &t);
            bad_text += units_length_from_mm(&u, t) != x;
        }
    }
    if (extended_arithmetic()) {
        CHECK(bad_mem == 0, "round trip in memory exact: %ld of %ld values differ", bad_mem,
              4 * n);
        CHECK(bad_text == 0, "round trip through %d-digit text exact: %ld of %ld differ",
              UNITS_DIGITS, bad_text, 4 * n);
    } else
        printf("ok - # SKIP exact round trip: long double arithmetic is not extended here "
               "(valgrind's emulation); %ld and %ld of %ld differ\n", bad_mem, bad_text, 4 * n);
    /* units_fmt: the fewest digits that read back to the same double (issue
     * 28 item 17: 1 MPa printed as 1.00000000000000002082) */
    char buf[64];
    u.stiffness_unit_gpa = 0.001, u.length_unit_mm = 0.19;
    units_fmt(buf, sizeof buf, &u, UNITS_STRESS, units_stress_from_mpa(&u, 1.0L));
    CHECK(strcmp(buf, "1") == 0, "units_fmt: 1 MPa at 0.001 GPa a unit prints as '%s'", buf);
    long bad_fmt = 0, long_fmt = 0;
    const int kinds[4] = {UNITS_STRESS, UNITS_MODULUS, UNITS_PERM, UNITS_LENGTH};
    for (int i = 0; i < 100000; i++) {
        double x = next_double();
        int k = kinds[i % 4];
        units_fmt(buf, sizeof buf, &u, k, x);
        long double t = strtold(buf, NULL);
        double back = k == UNITS_STRESS    ? units_stress_from_mpa(&u, t)
                      : k == UNITS_MODULUS ? units_modulus_from_gpa(&u, t)
                      : k == UNITS_PERM    ? units_perm_from_md(&u, t)
                                           : units_length_from_mm(&u, t);
        bad_fmt += back != x;
        long_fmt += strlen(buf) > 24; /* 17 digits, a point, an exponent */
    }
    if (extended_arithmetic())
        CHECK(bad_fmt == 0 && long_fmt == 0,
              "units_fmt: 100000 values read back exactly (%ld differ), none longer than 17 "
              "digits (%ld)", bad_fmt, long_fmt);
    /* the same through plain double arithmetic would not hold: count it, so
     * the test shows why long double is used (not an assertion on libm) */
    long bad_double = 0;
    u.stiffness_unit_gpa = 0.7;
    for (int i = 0; i < 100000; i++) {
        double x = next_double(), y = x * (0.7 * 1000.0);
        bad_double += y / (0.7 * 1000.0) != x;
    }
    CHECK(bad_double > 0, "plain double x*f/f is not exact (%ld of 100000 differ)", bad_double);

    /* the reader */
    char err[512];
    const char *p = "unit_units.tmp";
    FILE *f = fopen(p, "w");
    fprintf(f, "# a sandstone\nstiffness_unit_gpa 0.05\nlength_unit_mm 0.2 # fine grains\n");
    fclose(f);
    CHECK(units_read(p, &u, err, sizeof err) == DEM_OK && u.stiffness_unit_gpa == 0.05 &&
              u.length_unit_mm == 0.2 && u.viscosity_mpa_s == 1,
          "units file read");
    const char *bad[][2] = {{"stiffness_unit_gpa 0\n", "unit_units.tmp:1: stiffness_unit_gpa must be a positive number, not '0'"},
                            {"length_unit_mm 1\nlength_unit_mm 2\n", "unit_units.tmp:2: key length_unit_mm given twice"},
                            {"\nstiffnes_unit_gpa 1\n", "unit_units.tmp:2: unknown key 'stiffnes_unit_gpa'"},
                            {"viscosity_mpa_s 1 2\n", "unit_units.tmp:1: one value expected after viscosity_mpa_s, found '2' too"},
                            {"layer_thickness_mm abc\n", "unit_units.tmp:1: layer_thickness_mm must be a positive number, not 'abc'"}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        f = fopen(p, "w");
        fputs(bad[k][0], f);
        fclose(f);
        err[0] = 0;
        dem_status st = units_read(p, &u, err, sizeof err);
        CHECK(st == DEM_EDATA && strncmp(err, bad[k][1], strlen(bad[k][1])) == 0,
              "bad units file %zu: '%s'", k, err);
    }
    remove(p);
    return unit_failures != 0;
}
