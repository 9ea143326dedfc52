/* tests/core/test_camera.c -- lens distortion (ltcir/camera.h): the undistortion against the forward model
 * evaluated in double, rays against projection, the pinhole path unchanged, and the fold of a strong barrel
 * distortion reported as non-convergence; the frustum test against projection. */
#include <math.h>

#include "ltc_test.h"
#include "ltcir/camera.h"

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static double rnd(void) /* uniform in [0, 1) */
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}
static double rnd_in(double a, double b)
{
    return a + (b - a) * rnd();
}

/* the forward model of camera.h in double: normalised (u, v) -> image (x, y) */
static void distort_d(const ltc_camera *c, double u, double v, double *x, double *y)
{
    double k1 = c->distortion[0], k2 = c->distortion[1], p1 = c->distortion[2], p2 = c->distortion[3];
    double r2 = u * u + v * v, s = k1 * r2 + k2 * r2 * r2;
    double ud = u * (1 + s) + 2 * p1 * u * v + p2 * (r2 + 2 * u * u);
    double vd = v * (1 + s) + 2 * p2 * u * v + p1 * (r2 + 2 * v * v);
    *x = c->fx * ud + c->cx;
    *y = c->fy * vd + c->cy;
}

static void make_camera(ltc_camera *c, uint32_t w, uint32_t h, float f, const float k[4])
{
    memset(c, 0, sizeof *c);
    CHECK(ltc_camera_intrinsics(c, w, h, 0.0f, f, f * 1.001f, 0.5f * (float)w + 3.25f, 0.5f * (float)h - 2.5f, NULL) ==
          LTC_OK);
    c->c2w[0] = c->c2w[5] = c->c2w[10] = c->c2w[15] = 1.0f;
    memcpy(c->distortion, k, sizeof c->distortion);
}

/* COLMAP-like lenses from a phone (4032 x 3024, mild barrel), a DSLR (12 MP) and a wide action camera (strong
 * barrel plus tangential terms): every pixel of a 41 x 31 grid reaching the corners undistorts (converges) and
 * distorts back, in double, to within 2e-4 pixels. The largest error is printed (docs/conventions.md quotes it). */
static void undistort_roundtrip(void)
{
    static const struct {
        uint32_t w, h;
        float f, k[4];
    } lens[] = {
        {4032, 3024, 3100.0f, {0.08f, -0.12f, 0.0f, 0.0f}},          /* RADIAL */
        {4000, 3000, 3400.0f, {-0.05f, 0.0f, 0.0f, 0.0f}},           /* SIMPLE_RADIAL */
        {1920, 1080, 1000.0f, {-0.2f, 0.03f, 0.0008f, -0.0005f}},    /* OPENCV, wide */
        {640, 480, 500.0f, {0.01f, 0.002f, -0.001f, 0.0012f}},        /* OPENCV, small */
    };
    size_t l;
    double worst = 0.0;
    for (l = 0; l < sizeof lens / sizeof lens[0]; l++) {
        ltc_camera c;
        int i, j, failed = 0;
        double lens_worst = 0.0;
        make_camera(&c, lens[l].w, lens[l].h, lens[l].f, lens[l].k);
        CHECK(ltc_camera_validate(&c, NULL) == LTC_OK);
        for (i = 0; i <= 30; i++)
            for (j = 0; j <= 40; j++) {
                float x = (float)lens[l].w * (float)j / 40.0f, y = (float)lens[l].h * (float)i / 30.0f, u, v;
                double xb, yb, e;
                if (!ltc_camera_undistort(&c, x, y, &u, &v)) {
                    failed++;
                    continue;
                }
                distort_d(&c, u, v, &xb, &yb);
                e = fmax(fabs(xb - x), fabs(yb - y));
                lens_worst = fmax(lens_worst, e);
            }
        CHECK_MSG(failed == 0, "lens %zu: %d grid points did not converge", l, failed);
        CHECK_MSG(lens_worst < 2e-4, "lens %zu: re-projection error %.3g px", l, lens_worst);
        worst = fmax(worst, lens_worst);
    }
    printf("undistort: largest re-projection error %.3g px\n", worst);
}

/* Random world points in front of random distorted cameras: ltc_camera_project (through D), then the ray of
 * that pixel passes within 1e-5 (relative to the distance) of the point. */
static void ray_vs_project(void)
{
    int n, hit = 0;
    double worst = 0.0;
    for (n = 0; n < 2000; n++) {
        ltc_camera c;
        float k[4], p[3], x, y, depth, o[3], d[3], eye[3], target[3];
        double t, q[3], e;
        int m;
        k[0] = (float)rnd_in(-0.25, 0.25), k[1] = (float)rnd_in(-0.05, 0.05);
        k[2] = (float)rnd_in(-1e-3, 1e-3), k[3] = (float)rnd_in(-1e-3, 1e-3);
        for (m = 0; m < 3; m++) {
            eye[m] = (float)rnd_in(-5, 5);
            target[m] = (float)rnd_in(-0.5, 0.5);
        }
        if (ltc_camera_look_at(&c, 1600, 1200, (float)rnd_in(0.6, 1.2), eye, target, NULL) != LTC_OK)
            continue;
        memcpy(c.distortion, k, sizeof k);
        for (m = 0; m < 3; m++)
            p[m] = target[m] + (float)rnd_in(-0.7, 0.7);
        if (!ltc_camera_project(&c, p, &x, &y, &depth) || x < 0 || y < 0 || x > 1600 || y > 1200)
            continue;
        hit++;
        ltc_camera_ray(&c, x, y, o, d);
        t = 0.0;
        for (m = 0; m < 3; m++)
            t += ((double)p[m] - o[m]) * d[m];
        e = 0.0;
        for (m = 0; m < 3; m++) {
            q[m] = o[m] + t * d[m] - p[m];
            e += q[m] * q[m];
        }
        e = sqrt(e) / t;
        worst = fmax(worst, e);
    }
    CHECK_MSG(hit > 1000, "only %d points in view", hit);
    CHECK_MSG(worst < 1e-5, "ray misses the projected point by %.3g of its distance", worst);
    printf("ray vs project: %d points, worst miss %.3g of the distance\n", hit, worst);
}

/* Zero distortion: the pinhole formulas bit for bit; ltc_camera_intrinsics clears a previous distortion;
 * validate refuses a NaN or huge coefficient by name. */
static void pinhole_unchanged(void)
{
    ltc_camera c;
    ltc_error err;
    float u, v, x, y;
    static const float k[4] = {0.1f, 0.0f, 0.0f, 0.0f};
    make_camera(&c, 64, 48, 50.0f, k);
    CHECK(ltc_camera_intrinsics(&c, 64, 48, 0.0f, 50.0f, 0.0f, 0.0f, 0.0f, NULL) == LTC_OK);
    CHECK(c.distortion[0] == 0.0f);
    CHECK(ltc_camera_undistort(&c, 10.5f, 40.5f, &u, &v) == 1);
    CHECK(u == (10.5f - c.cx) / c.fx && v == (40.5f - c.cy) / c.fy);
    ltc_camera_distort(&c, u, v, &x, &y);
    CHECK_NEAR(x, 10.5, 1e-5, 0);
    CHECK_NEAR(y, 40.5, 1e-5, 0);
    c.distortion[2] = NAN;
    CHECK(ltc_camera_validate(&c, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "p1") != NULL, "%s", err.message);
    c.distortion[2] = 0.0f;
    c.distortion[1] = 1e6f;
    CHECK(ltc_camera_validate(&c, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "k2") != NULL, "%s", err.message);
}

/* SIMPLE_RADIAL along the x axis: u' = u (1 + k1 u^2), solved in closed form (Cardano, one real root for
 * k1 > 0); and a strong barrel k1 = -0.5 beyond its fold (u' = u - 0.5 u^3 peaks at u = sqrt(2/3), u' = 0.544):
 * an image point past it has no inverse, reported as 0. */
static void radial_closed_form(void)
{
    ltc_camera c;
    float k[4] = {0.3f, 0.0f, 0.0f, 0.0f}, u, v;
    int i;
    make_camera(&c, 1000, 1000, 500.0f, k);
    c.cx = c.cy = 500.0f;
    c.fy = c.fx;
    for (i = 1; i <= 10; i++) {
        double ud = 0.1 * i, q = ud / (2 * 0.3f), pp = 1.0 / (3 * 0.3f);
        double disc = sqrt(q * q + pp * pp * pp);
        double want = cbrt(q + disc) + cbrt(q - disc); /* root of k1 u^3 + u - ud */
        CHECK(ltc_camera_undistort(&c, 500.0f + 500.0f * (float)ud, 500.0f, &u, &v) == 1);
        CHECK_NEAR(u, want, 1e-6, 1e-6);
        CHECK(fabsf(v) < 1e-7f);
    }
    c.distortion[0] = -0.5f;
    CHECK(ltc_camera_undistort(&c, 500.0f + 500.0f * 0.5f, 500.0f, &u, &v) == 1); /* inside the fold */
    CHECK_NEAR(u - 0.5 * (double)u * u * u, 0.5, 1e-6, 0);
    CHECK(ltc_camera_undistort(&c, 500.0f + 500.0f * 0.6f, 500.0f, &u, &v) == 0); /* past it */
    CHECK(u - u == 0.0f && v - v == 0.0f);
}

/* ltc_camera_sees_box against projection: cameras aimed near a unit box from random places (some facing away), and
 * boxes of random size and place. Whenever a point sampled in the box projects inside the image, the box must be
 * reported seen (the test is conservative); boxes behind the camera or far off one side must be reported unseen.
 * Both answers must occur, so the check cannot pass by always answering one way. */
static void sees_box(void)
{
    int trial, seen = 0, unseen = 0, missed = 0;
    for (trial = 0; trial < 400; trial++) {
        ltc_camera c;
        float eye[3], target[3], bmin[3], bmax[3];
        int k, s, visible = 0;
        for (k = 0; k < 3; k++) {
            eye[k] = (float)rnd_in(-4.0, 4.0);
            target[k] = (float)rnd_in(-6.0, 6.0);
        }
        eye[0] += eye[0] >= 0.0f ? 1.5f : -1.5f; /* not inside the boxes' range on x */
        if (ltc_camera_look_at(&c, 64u + (uint32_t)(rnd() * 200.0), 48u + (uint32_t)(rnd() * 150.0),
                               (float)rnd_in(0.3, 1.6), eye, target, NULL) != LTC_OK)
            continue;
        for (k = 0; k < 3; k++) {
            float a = (float)rnd_in(-1.0, 1.0), h = (float)rnd_in(0.01, 0.6);
            bmin[k] = a - h;
            bmax[k] = a + h;
        }
        for (s = 0; s < 200 && !visible; s++) {
            float p[3], x, y, depth;
            for (k = 0; k < 3; k++)
                p[k] = bmin[k] + (float)rnd() * (bmax[k] - bmin[k]);
            if (s < 8) /* the corners first */
                for (k = 0; k < 3; k++)
                    p[k] = (s >> k) & 1 ? bmax[k] : bmin[k];
            visible = ltc_camera_project(&c, p, &x, &y, &depth) && x >= 0.0f && y >= 0.0f &&
                      x < (float)c.width && y < (float)c.height;
        }
        if (ltc_camera_sees_box(&c, bmin, bmax))
            seen++;
        else {
            unseen++;
            missed += visible;
        }
    }
    CHECK(missed == 0);
    CHECK(seen > 40 && unseen > 40);
    {
        /* a camera at +3 on z looking down -z (the identity pose) */
        ltc_camera c;
        static const float behind_min[3] = {-1, -1, 4}, behind_max[3] = {1, 1, 6};
        static const float ahead_min[3] = {-1, -1, -1}, ahead_max[3] = {1, 1, 1};
        static const float side_min[3] = {40, -1, -1}, side_max[3] = {42, 1, 1};
        static const float around_min[3] = {-10, -10, -10}, around_max[3] = {10, 10, 10};
        static const float k0[4] = {0, 0, 0, 0};
        make_camera(&c, 100, 80, 100.0f, k0);
        c.c2w[11] = 3.0f;
        CHECK(ltc_camera_sees_box(&c, ahead_min, ahead_max) == 1);
        CHECK(ltc_camera_sees_box(&c, behind_min, behind_max) == 0);
        CHECK(ltc_camera_sees_box(&c, side_min, side_max) == 0);
        CHECK(ltc_camera_sees_box(&c, around_min, around_max) == 1); /* the camera inside the box */
    }
}

LTC_TEST_MAIN({"undistort_roundtrip", undistort_roundtrip}, {"ray_vs_project", ray_vs_project},
              {"pinhole_unchanged", pinhole_unchanged}, {"radial_closed_form", radial_closed_form},
              {"sees_box", sees_box})
