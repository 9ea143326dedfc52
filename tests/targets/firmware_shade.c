/* tests/targets/firmware_shade.c -- a firmware-style ltcir program: no OS, no heap, one static buffer.
 *
 * It serialises the default MLP weights to ltcir's little-endian weights format and parses them back into
 * an arena (so a big-endian target proves the format), builds an 80-triangle gradation light, and shades a
 * handful of points with the MLP mapper through the serial port, first one by one and then as a batch
 * (which must give the same bits). It prints one `name value` line per result with 9 significant digits:
 * CI runs it on the host and on a Cortex-M4F (qemu-system-arm) and compares (`--expect` and `--tol`).
 * Exit status: 0 ok, 1 a library call failed, 2 the results disagree with --expect, 3 a fault (start-up). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/ltcir.h"
#include "ltcir/mapper.h"
#include "ltcir/port_serial.h"
#include "ltcir/shade.h"

#define ARENA_BYTES (64u * 1024u) /* the peak is 49 736 bytes, 41 260 of them the parsed weights */
#define POINTS 4

static unsigned char arena_mem[ARENA_BYTES + LTC_ARENA_BASE_ALIGN];
static unsigned char weights_file[48 * 1024]; /* the default weights file is 40 620 bytes */

static void sky(void *user, const float d[3], float rgb[3])
{
    float up = d[2] > 0.0f ? d[2] : 0.0f;
    float sun = d[0] * 0.6f + d[2] * 0.8f;
    (void)user;
    sun = sun > 0.0f ? sun * sun * sun * sun : 0.0f;
    rgb[0] = 0.1f + 0.5f * up + 2.0f * sun;
    rgb[1] = 0.15f + 0.6f * up + 1.8f * sun;
    rgb[2] = 0.3f + 0.8f * up + 1.2f * sun;
}

static int fail(const char *what, const ltc_error *err)
{
    printf("error %s: %s: %s\n", what, ltc_status_str(err->status), err->message);
    return 1;
}

int main(int argc, char **argv)
{
    static const float nrm[POINTS][3] = {{0, 0, 1}, {0.3f, 0, 0.95f}, {0, -0.6f, 0.8f}, {0.5f, 0.5f, 0.7f}};
    static const float view[POINTS][3] = {{0, 0, 1}, {0.7f, 0.1f, 0.7f}, {-0.2f, 0.3f, 0.9f}, {0.9f, -0.1f, 0.2f}};
    static const ltc_surface mats[POINTS] = {{{0.8f, 0.1f, 0.1f}, 0.25f, 0.0f},
                                              {{0.1f, 0.8f, 0.1f}, 0.6f, 0.0f},
                                              {{1.0f, 0.78f, 0.34f}, 0.35f, 1.0f},
                                              {{0.1f, 0.2f, 0.9f}, 0.45f, 0.0f}};
    double expect[POINTS * 3];
    int have_expect = 0, i, k, rc = 0;
    double tol = 1e-5;
    ltc_arena arena;
    ltc_error err;
    ltc_mlp def, mlp;
    ltc_mapper mapper;
    ltc_light_mesh mesh;
    ltc_port port;
    ltc_simd_backend backend = ltc_simd_best();
    size_t written = 0;
    float rgb[POINTS][3];

    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--expect") && i + 1 < argc) {
            char *p = argv[++i];
            for (k = 0; k < POINTS * 3; k++) {
                expect[k] = strtod(p, &p);
                if (*p == ',')
                    p++;
            }
            have_expect = 1;
        } else if (!strcmp(argv[i], "--tol") && i + 1 < argc) {
            tol = strtod(argv[++i], NULL);
        }
    }
    ltc_error_clear(&err);
    ltc_arena_init(&arena, arena_mem, sizeof arena_mem);
    ltc_port_serial(&port);

    /* the weights through the little-endian file format */
    ltc_mlp_default(&def);
    if (ltc_mlp_write(&def, weights_file, sizeof weights_file, &written, &err) != LTC_OK)
        return fail("ltc_mlp_write", &err);
    if (ltc_mlp_read(&mlp, weights_file, written, &arena, &err) != LTC_OK)
        return fail("ltc_mlp_read", &err);
    if (ltc_mapper_init_mlp(&mapper, &mlp, &err) != LTC_OK)
        return fail("ltc_mapper_init_mlp", &err);
    if (ltc_light_icosphere(&mesh, 1, LTC_GRADATION_LINEAR, sky, NULL, &arena, &err) != LTC_OK)
        return fail("ltc_light_icosphere", &err);

    /* %lu, not %zu: newlib's printf on small targets lacks C99's z modifier */
    printf("ltcir %s firmware_shade: %lu light triangles, SIMD %s, weights file %lu bytes\n", ltc_version(),
           (unsigned long)mesh.triangle_count, ltc_simd_name(backend), (unsigned long)written);
    for (i = 0; i < POINTS; i++) {
        if (ltc_shade_point(&mapper, &mesh, backend, nrm[i], view[i], &mats[i], &arena, rgb[i], NULL, &err) != LTC_OK)
            return fail("ltc_shade_point", &err);
        printf("rgb%d %.9g %.9g %.9g\n", i, (double)rgb[i][0], (double)rgb[i][1], (double)rgb[i][2]);
        if (!(rgb[i][0] > 0.0f) || !(rgb[i][1] > 0.0f) || !(rgb[i][2] > 0.0f))
            rc = 2;
    }
    /* the batch path gives the same bits */
    {
        float *a[LTC_SHADE_POINT_ARRAYS];
        ltc_shade_points p;
        for (k = 0; k < LTC_SHADE_POINT_ARRAYS; k++)
            if (ltc_arena_alloc_array(&arena, POINTS, sizeof(float), 0, (void **)&a[k]) != LTC_OK)
                return printf("error arena too small\n"), 1;
        for (i = 0; i < POINTS; i++) {
            for (k = 0; k < 3; k++) {
                a[k][i] = nrm[i][k];
                a[3 + k][i] = view[i][k];
                a[6 + k][i] = mats[i].base_color[k];
            }
            a[9][i] = mats[i].roughness;
            a[10][i] = mats[i].metallic;
        }
        ltc_shade_points_bind(&p, POINTS, a);
        if (ltc_shade_batch(&mapper, &mesh, backend, &p, &port, &arena, &err) != LTC_OK)
            return fail("ltc_shade_batch", &err);
        for (i = 0; i < POINTS; i++)
            for (k = 0; k < 3; k++)
                if (memcmp(&a[11 + k][i], &rgb[i][k], sizeof(float)) != 0) {
                    printf("mismatch batch point %d channel %d: %.9g vs %.9g\n", i, k, (double)a[11 + k][i],
                           (double)rgb[i][k]);
                    rc = 2;
                }
    }
    printf("arena_peak_bytes %lu\n", (unsigned long)ltc_arena_high_water(&arena));
    if (have_expect) {
        double worst = 0.0;
        for (i = 0; i < POINTS; i++)
            for (k = 0; k < 3; k++) {
                double d = fabs((double)rgb[i][k] - expect[3 * i + k]) / fabs(expect[3 * i + k]);
                if (d > worst)
                    worst = d;
            }
        printf("max_relative_difference %.3g (tolerance %.3g)\n", worst, tol);
        if (!(worst <= tol))
            rc = 2;
    }
    printf("%s\n", rc ? "firmware_shade FAILED" : "firmware_shade ok");
    return rc;
}
