/* tests/core/test_simd.c -- the SIMD scaffold: every built back end against the scalar reference. */
#include "ltcir/simd.h"
#include "simd/kernels.h"
#include "ltc_test.h"

#define N 1003 /* not a multiple of any width: exercises the tails */

static void t_backends(void)
{
    int b, n_built = 0;
    CHECK(ltc_simd_built(LTC_SIMD_SCALAR) && ltc_simd_supported(LTC_SIMD_SCALAR));
    CHECK(!ltc_simd_built(LTC_SIMD_BACKEND_COUNT));
    CHECK_STR(ltc_simd_name(LTC_SIMD_AVX2), "avx2");
    CHECK_STR(ltc_simd_name(LTC_SIMD_AVX512), "avx512");
    CHECK(ltc_simd_width(LTC_SIMD_AVX512) == 16);
    /* the values the enum had before AVX-512 was appended (ABI) */
    CHECK(LTC_SIMD_SCALAR == 0 && LTC_SIMD_SSE2 == 1 && LTC_SIMD_AVX2 == 2 && LTC_SIMD_NEON == 3 && LTC_SIMD_AVX512 == 4);
    /* an AVX-512 CPU always has AVX2 (the dispatch checks both) */
    if (ltc_simd_supported(LTC_SIMD_AVX512))
        CHECK(ltc_simd_supported(LTC_SIMD_AVX2));
    CHECK(ltc_simd_supported(ltc_simd_best()));
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) {
        n_built += ltc_simd_built((ltc_simd_backend)b);
        if (ltc_simd_supported((ltc_simd_backend)b))
            CHECK(ltc_simd_width(ltc_simd_best()) >= ltc_simd_width((ltc_simd_backend)b));
        printf("backend %-6s built %d supported %d\n", ltc_simd_name((ltc_simd_backend)b),
               ltc_simd_built((ltc_simd_backend)b), ltc_simd_supported((ltc_simd_backend)b));
    }
    CHECK_EQ_INT(n_built, LTC_TEST_SIMD_BACKENDS); /* what CMake said it would build */
    printf("simd_best %s\n", ltc_simd_name(ltc_simd_best()));
}

static void fill(ltc_test_rng *r, float *x, float *y, float *z)
{
    size_t i;
    for (i = 0; i < N; i++) {
        double s = pow(10.0, 8.0 * ltc_test_uniform(r) - 4.0);
        x[i] = (float)((ltc_test_uniform(r) * 2 - 1) * s);
        y[i] = (float)((ltc_test_uniform(r) * 2 - 1) * s);
        z[i] = (float)((ltc_test_uniform(r) * 2 - 1) * s);
    }
    /* the special cases */
    x[0] = y[0] = z[0] = 0.0f;
    x[1] = (float)NAN;
    y[2] = (float)INFINITY;
    x[3] = 1e-35f, y[3] = 0.0f, z[3] = 0.0f;
    x[4] = 2e38f, y[4] = 2e38f, z[4] = 0.0f;
    x[N - 1] = 0.0f, y[N - 1] = 0.0f, z[N - 1] = -5.0f;
}

static void t_normalize3(void)
{
    static float rx[N], ry[N], rz[N], rl[N], x[N], y[N], z[N], l[N];
    ltc_test_rng rng = {42};
    int b;
    size_t i;
    fill(&rng, rx, ry, rz);
    ltc__normalize3_scalar(N, rx, ry, rz, rl);
    /* the reference itself: unit length, zero for the special cases */
    for (i = 0; i < N; i++) {
        double n2 = (double)rx[i] * rx[i] + (double)ry[i] * ry[i] + (double)rz[i] * rz[i];
        if (i >= 1 && i <= 4)
            CHECK(rx[i] == 0.0f && ry[i] == 0.0f && rz[i] == 0.0f && rl[i] == 0.0f);
        else if (i > 0)
            CHECK_NEAR(n2, 1.0, 1e-6, 0.0);
    }
    CHECK(rl[0] == 0.0f && rz[N - 1] == -1.0f && rl[N - 1] == 5.0f);
    for (b = 1; b < LTC_SIMD_BACKEND_COUNT; b++) {
        ltc_test_rng r2 = {42};
        if (!ltc_simd_supported((ltc_simd_backend)b))
            continue;
        fill(&r2, x, y, z);
        CHECK(ltc__normalize3_on((ltc_simd_backend)b, N, x, y, z, l));
        for (i = 0; i < N; i++) {
            /* FMA back ends round the length once, the others twice: allow 4 ulps */
            CHECK_NEAR(x[i], rx[i], 1e-30, 4.8e-7);
            CHECK_NEAR(y[i], ry[i], 1e-30, 4.8e-7);
            CHECK_NEAR(z[i], rz[i], 1e-30, 4.8e-7);
            CHECK_NEAR(l[i], rl[i], 1e-30, 4.8e-7);
        }
    }
    /* AVX-512 and AVX2 run the same operations, FMA included: their results agree bit for bit */
    if (ltc_simd_supported(LTC_SIMD_AVX512) && ltc_simd_supported(LTC_SIMD_AVX2)) {
        ltc_test_rng r2 = {42}, r3 = {42};
        unsigned bad = 0;
        fill(&r2, rx, ry, rz);
        fill(&r3, x, y, z);
        CHECK(ltc__normalize3_on(LTC_SIMD_AVX2, N, rx, ry, rz, rl));
        CHECK(ltc__normalize3_on(LTC_SIMD_AVX512, N, x, y, z, l));
        for (i = 0; i < N; i++)
            bad += memcmp(&x[i], &rx[i], sizeof(float)) != 0 || memcmp(&y[i], &ry[i], sizeof(float)) != 0 ||
                   memcmp(&z[i], &rz[i], sizeof(float)) != 0 || memcmp(&l[i], &rl[i], sizeof(float)) != 0;
        printf("normalize3 avx512 vs avx2, %d vectors: %u not bit-identical\n", N, bad);
        CHECK(bad == 0);
    }
    /* every length 0 .. 40 (the tails of every width): the vectors beyond n are neither read nor written */
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) {
        size_t n;
        if (!ltc_simd_supported((ltc_simd_backend)b))
            continue;
        for (n = 0; n <= 40; n++) {
            ltc_test_rng r2 = {7};
            fill(&r2, x, y, z);
            for (i = n; i < N; i++)
                x[i] = y[i] = z[i] = l[i] = -123.0f;
            memcpy(rx, x, sizeof rx), memcpy(ry, y, sizeof ry), memcpy(rz, z, sizeof rz);
            ltc__normalize3_scalar(n, rx, ry, rz, rl);
            CHECK(ltc__normalize3_on((ltc_simd_backend)b, n, x, y, z, l));
            for (i = 0; i < n; i++) {
                CHECK_NEAR(x[i], rx[i], 1e-30, 4.8e-7);
                CHECK_NEAR(l[i], rl[i], 1e-30, 4.8e-7);
            }
            for (i = n; i < 48; i++)
                CHECK_MSG(x[i] == -123.0f && y[i] == -123.0f && z[i] == -123.0f && l[i] == -123.0f,
                          "%s n %u: item %u written", ltc_simd_name((ltc_simd_backend)b), (unsigned)n, (unsigned)i);
        }
    }
    /* length output is optional; n = 0 touches nothing */
    x[0] = 3.0f, y[0] = 4.0f, z[0] = 0.0f;
    ltc__normalize3_scalar(1, x, y, z, NULL);
    /* casts: with FLT_EVAL_METHOD 1 (s390x) a bare 0.6f constant has double precision */
    CHECK(x[0] == (float)0.6f && y[0] == (float)0.8f);
    ltc__normalize3_scalar(0, NULL, NULL, NULL, NULL);
}

LTC_TEST_MAIN({"backends", t_backends}, {"normalize3", t_normalize3})
