/* tests/core/test_status.c -- status strings, the error detail and the stdio-free formatter. */
#include <stdio.h>

#include "ltcir/ltcir.h"
#include "ltc_test.h"

static void t_strings(void)
{
    int i, j;
    CHECK_STR(ltc_status_str(LTC_OK), "ok");
    CHECK_STR(ltc_status_str(LTC_ERR_NOMEM), "arena too small");
    for (i = 0; i < LTC_STATUS_COUNT; i++) {
        const char *s = ltc_status_str((ltc_status)i);
        CHECK(s != NULL && s[0] != '\0');
        CHECK_MSG(strcmp(s, "unknown status") != 0, "status %d has no name", i);
        for (j = 0; j < i; j++)
            CHECK_MSG(strcmp(s, ltc_status_str((ltc_status)j)) != 0, "statuses %d and %d share a name", i, j);
    }
    CHECK_STR(ltc_status_str(LTC_STATUS_COUNT), "unknown status");
    CHECK_STR(ltc_status_str((ltc_status)-1), "unknown status");
}

static void t_error_detail(void)
{
    ltc_error e1, e2;
    ltc_error_clear(&e1);
    ltc_error_clear(&e2);
    CHECK(ltc_error_set(&e1, LTC_ERR_FORMAT, "accessor %u: count %zu exceeds %s", 3u, (size_t)99, "buffer") ==
          LTC_ERR_FORMAT);
    CHECK(e1.status == LTC_ERR_FORMAT);
    CHECK_STR(e1.message, "accessor 3: count 99 exceeds buffer");
    /* no global state: the other struct is untouched */
    CHECK(e2.status == LTC_OK && e2.message[0] == '\0');
    CHECK(ltc_error_set(NULL, LTC_ERR_IO, "x") == LTC_ERR_IO);
    /* a long message is truncated and NUL-terminated */
    {
        char longs[600];
        memset(longs, 'a', sizeof longs - 1);
        longs[sizeof longs - 1] = '\0';
        ltc_error_set(&e2, LTC_ERR_LIMIT, "%s", longs);
        CHECK(strlen(e2.message) == LTC_ERROR_MESSAGE_MAX - 1);
    }
}

static void t_format(void)
{
    char b[128];
#ifdef LTC_CORE_DOUBLE
    static const double vals[] = {0.0, 1.0, -2.5, 1e-7, 123456789.0, 3.14159265358979, 1e300, 6.02e23, 0.5,
                                  9.9999996, 0.000123456, 100000.0, 1000000.0};
    static const int precs[] = {-1, 1, 3, 6, 9};
#else /* float arithmetic: values a float holds well, at most 6 digits */
    static const double vals[] = {0.0, 1.0, -2.5, 0.5, 0.125, 3.140625, 100000.0, 1000000.0, 6.0e20, 0.0009765625};
    static const int precs[] = {-1, 1, 3, 6};
#endif
    size_t i, k;
    CHECK(ltc_format(b, sizeof b, "%d %i %u %ld %lu %zu %x %c %s %%", -42, 7, 42u, -1234567890L, 3000000000UL,
                     (size_t)12345, 255u, 'Z', "str") == strlen("-42 7 42 -1234567890 3000000000 12345 ff Z str %"));
    CHECK_STR(b, "-42 7 42 -1234567890 3000000000 12345 ff Z str %");
    /* %g, %e and %f agree with the C library's printf on typical values */
    for (i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        for (k = 0; k < sizeof precs / sizeof precs[0]; k++) {
            char ref[128], fmt[16];
            const char *convs = "gef";
            int c;
            for (c = 0; c < 3; c++) {
                if (convs[c] == 'f' && vals[i] > 1e17)
                    continue;
                if (precs[k] < 0)
                    snprintf(fmt, sizeof fmt, "%%%c", convs[c]);
                else
                    snprintf(fmt, sizeof fmt, "%%.%d%c", precs[k], convs[c]);
                snprintf(ref, sizeof ref, fmt, vals[i]);
                ltc_format(b, sizeof b, fmt, vals[i]);
                CHECK_MSG(strcmp(b, ref) == 0, "format '%s' of %.17g: got '%s', printf says '%s'", fmt, vals[i], b,
                          ref);
            }
        }
    }
    ltc_format(b, sizeof b, "%g %g", (double)NAN, (double)INFINITY);
    CHECK_STR(b, "nan inf");
    /* truncation reports the full length */
    CHECK(ltc_format(b, 5, "%s", "abcdefgh") == 8);
    CHECK_STR(b, "abcd");
    CHECK(ltc_format(NULL, 0, "%d", 12345) == 5);
    { /* unknown conversions and a trailing '%' are copied literally */
        const char *odd = "%q %";
        ltc_format(b, sizeof b, odd, 0);
        CHECK_STR(b, "%q %");
    }
}

static void t_version(void)
{
    char expect[32];
    snprintf(expect, sizeof expect, "%d.%d.%d", LTC_VERSION_MAJOR, LTC_VERSION_MINOR, LTC_VERSION_PATCH);
    CHECK_STR(ltc_version(), expect);
    CHECK_STR(ltc_version(), LTC_TEST_PROJECT_VERSION); /* CMake's project version, from the same header */
    CHECK(ltc_version_number() == LTC_VERSION_NUMBER);
}

LTC_TEST_MAIN({"strings", t_strings}, {"error_detail", t_error_detail}, {"format", t_format},
              {"version", t_version})
