/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Stream format: bit-exact round trips of awkward doubles and integers
 * through both encodings, header and section operations. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stream.h"
#include "unit.h"

static void roundtrip(dem_stream *in, dem_encoding enc, dem_stream *out)
{
    char *buf = NULL;
    size_t len = 0;
    char err[512];
    FILE *f = open_memstream(&buf, &len);
    int rc = dem_write(in, f, enc);
    fclose(f);
    CHECK(rc == 0, "write %s", enc == DEM_TEXT ? "text" : "binary");
    f = fmemopen(buf, len, "rb");
    rc = dem_read_file(out, f, "mem", err, sizeof err);
    fclose(f);
    CHECK(rc == 0, "read back %s: %s", enc == DEM_TEXT ? "text" : "binary", rc ? err : "");
    free(buf);
}

int main(void)
{
    dem_stream s;
    dem_stream_init(&s);
    dem_set(&s, "box_width", "10");
    dem_set_double(&s, "pi", 3.141592653589793);
    const double special[] = {0.0, -0.0, 0.1, 1.0 / 3.0, 5e-324, 2.2250738585072014e-308,
                              1.7976931348623157e308, -1e-300, 123456789.123456789, 6.02214076e23};
    size_t nspec = sizeof special / sizeof special[0];
    size_t n = nspec + 1000;
    dem_section *sec = dem_new_section(&s, "vals", "id:i v:f w:f", n);
    srand(7);
    for (size_t i = 0; i < n; i++) {
        DEM_I(sec, i, 0) = (int64_t)i * (i % 2 ? -1 : 1) * 1000000007LL;
        double v = i < nspec ? special[i] : ((double)rand() / RAND_MAX - 0.5) * pow(10.0, (double)(rand() % 600 - 300));
        DEM_F(sec, i, 1) = v;
        DEM_F(sec, i, 2) = -v;
    }
    DEM_I(sec, 0, 0) = INT64_MIN;
    DEM_I(sec, 1, 0) = INT64_MAX;
    for (int e = 0; e < 2; e++) {
        dem_stream back;
        roundtrip(&s, e ? DEM_BINARY : DEM_TEXT, &back);
        dem_section *b = dem_find(&back, "vals");
        CHECK(b && b->nrow == n && b->ncol == 3, "section shape survives");
        int same = b != NULL;
        for (size_t i = 0; b && i < n; i++) {
            if (DEM_I(b, i, 0) != DEM_I(sec, i, 0) ||
                memcmp(&DEM_F(b, i, 1), &DEM_F(sec, i, 1), 8) != 0 ||
                memcmp(&DEM_F(b, i, 2), &DEM_F(sec, i, 2), 8) != 0)
                same = 0;
        }
        CHECK(same, "%zu rows of doubles and int64 bit-identical after %s", n,
              e ? "binary" : "text");
        CHECK(dem_get(&back, "box_width") && strcmp(dem_get(&back, "box_width"), "10") == 0,
              "header value kept");
        dem_stream_free(&back);
    }
    /* replacing a section keeps its position */
    dem_new_section(&s, "other", "a:i", 1);
    dem_new_section(&s, "vals", "x:f", 2);
    CHECK(s.nsec == 2 && strcmp(s.sec[0]->name, "vals") == 0 && s.sec[0]->ncol == 1,
          "replaced section keeps its place");
    dem_remove_section(&s, "vals");
    CHECK(s.nsec == 1 && strcmp(s.sec[0]->name, "other") == 0, "remove section");
    size_t r = dem_add_row(s.sec[0]);
    CHECK(r == 1 && s.sec[0]->nrow == 2 && DEM_I(s.sec[0], 1, 0) == 0, "add_row zeroes");
    char err[256];
    double v;
    CHECK(dem_get_double(&s, "pi", &v, err, sizeof err) == 0 && v == 3.141592653589793,
          "header double exact");
    CHECK(dem_get_double(&s, "nokey", &v, err, sizeof err) != 0 && strstr(err, "missing header key"),
          "missing key message: %s", err);
    dem_stream_free(&s);
    /* the number rule (docs/FORMAT.md "Numbers"), issue 18 item 9 */
    {
        static const struct { const char *s; int want; double v; } dc[] = {
            {"1.5", DEM_NUM_OK, 1.5},         {"-0", DEM_NUM_OK, -0.0},
            {"1.", DEM_NUM_OK, 1.0},          {".5", DEM_NUM_OK, 0.5},
            {"+2e3", DEM_NUM_OK, 2000},       {"1e-320", DEM_NUM_OK, 1e-320},
            {"4.9e-324", DEM_NUM_OK, 5e-324}, {"0e-999", DEM_NUM_OK, 0},
            {"0x10", DEM_NUM_SYNTAX, 0},      {"0x1p-2", DEM_NUM_SYNTAX, 0},
            {" 1", DEM_NUM_SYNTAX, 0},        {"1 ", DEM_NUM_SYNTAX, 0},
            {".", DEM_NUM_SYNTAX, 0},         {"1e", DEM_NUM_SYNTAX, 0},
            {"", DEM_NUM_SYNTAX, 0},          {"1e+", DEM_NUM_SYNTAX, 0},
            {"inf", DEM_NUM_NONFINITE, 0},    {"-Infinity", DEM_NUM_NONFINITE, 0},
            {"NaN", DEM_NUM_NONFINITE, 0},    {"1e999", DEM_NUM_RANGE, 0},
            {"-1e309", DEM_NUM_RANGE, 0},     {"1e-400", DEM_NUM_TINY, 0},
        };
        for (size_t k = 0; k < sizeof dc / sizeof dc[0]; k++) {
            double v = 12345;
            int got = dem_parse_double(dc[k].s, DEM_NUL, &v);
            CHECK(got == dc[k].want && (got != DEM_NUM_OK || memcmp(&v, &dc[k].v, 8) == 0),
                  "dem_parse_double('%s') = %d (want %d), %.17g", dc[k].s, got, dc[k].want, v);
        }
        double v = 0;
        CHECK(dem_parse_double("2.5x", 3, &v) == DEM_NUM_OK && v == 2.5,
              "dem_parse_double parses only the given length");
        static const struct { const char *s; int want; long long v; } ic[] = {
            {"12", DEM_NUM_OK, 12}, {"-9223372036854775808", DEM_NUM_OK, INT64_MIN},
            {"+5", DEM_NUM_OK, 5},  {"9223372036854775808", DEM_NUM_RANGE, 0},
            {"1.0", DEM_NUM_SYNTAX, 0}, {"1e3", DEM_NUM_SYNTAX, 0}, {" 5", DEM_NUM_SYNTAX, 0},
            {"0x10", DEM_NUM_SYNTAX, 0},
        };
        for (size_t k = 0; k < sizeof ic / sizeof ic[0]; k++) {
            long long x = 12345;
            int got = dem_parse_int(ic[k].s, DEM_NUL, &x);
            CHECK(got == ic[k].want && (got != DEM_NUM_OK || x == ic[k].v),
                  "dem_parse_int('%s') = %d (want %d), %lld", ic[k].s, got, ic[k].want, x);
        }
    }
    UNIT_DONE();
}
