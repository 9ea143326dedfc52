/* tools/bench/bench_embree.c -- the speed anchor of ltcir-bench bvh: Embree 3 (Debian's libembree-dev, found by
 * CMake when installed; the bench builds without it) on the same mesh, rays and visibility workload as the core
 * BVH. Embree runs on one thread ("threads=1"), its default (high-quality off) static scene, triangles as given.
 * The visibility workload: the same points, origins and Arvo directions as ltc_visibility_compute, every ray
 * through rtcOccluded1, the fractions counted as the core counts them and compared with the core's. */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <embree3/rtcore.h>

#include "bench_embree.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct emb {
    RTCDevice dev;
    RTCScene scene;
} emb;

static int emb_build(emb *e, const ltc_mesh *m)
{
    RTCGeometry g;
    float *v;
    unsigned *ix;
    uint32_t n = m->index_count / 3u;
    e->dev = rtcNewDevice("threads=1");
    if (!e->dev)
        return 1;
    e->scene = rtcNewScene(e->dev);
    g = rtcNewGeometry(e->dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    v = (float *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m->vertex_count);
    ix = (unsigned *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n);
    if (!v || !ix)
        return 1;
    memcpy(v, m->positions, 3u * sizeof(float) * m->vertex_count);
    memcpy(ix, m->indices, 3u * sizeof(unsigned) * n);
    rtcCommitGeometry(g);
    rtcAttachGeometry(e->scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(e->scene);
    return 0;
}

static void emb_free(emb *e)
{
    rtcReleaseScene(e->scene);
    rtcReleaseDevice(e->dev);
}

static int occluded(RTCScene s, const float o[3], const float d[3])
{
    struct RTCIntersectContext ctx;
    struct RTCRay r;
    rtcInitIntersectContext(&ctx);
    r.org_x = o[0], r.org_y = o[1], r.org_z = o[2];
    r.dir_x = d[0], r.dir_y = d[1], r.dir_z = d[2];
    r.tnear = 0.0f, r.tfar = INFINITY, r.time = 0.0f, r.mask = 0xffffffffu, r.id = 0, r.flags = 0;
    rtcOccluded1(s, &ctx, &r);
    return r.tfar < 0.0f;
}

void bench_embree_mesh(const ltc_mesh *mesh, const ltc_scene *sc, const ltc_camera *cam, const ltc_gbuffer *gb,
                       const float *occ_dirs, unsigned occ_per_point, const ltc_light_mesh *L, unsigned rays,
                       const uint8_t *core_fraction, double core_cpu, double core_ref_cpu)
{
    emb e;
    double t0, tb, tp, to, tv;
    uint32_t i, j, p;
    unsigned long hits = 0, occl = 0;
    size_t T = L->triangle_count, t, diff = 0, traced = 0;
    float *dirs;
    t0 = cpu_now();
    if (emb_build(&e, mesh) != 0) {
        fprintf(stderr, "bvh: embree: no device\n");
        return;
    }
    tb = cpu_now() - t0;
    t0 = cpu_now();
    for (i = 0; i < cam->height; i++)
        for (j = 0; j < cam->width; j++) {
            struct RTCIntersectContext ctx;
            struct RTCRayHit rh;
            float o[3], d[3];
            ltc_camera_ray(cam, (float)j + 0.5f, (float)i + 0.5f, o, d);
            rtcInitIntersectContext(&ctx);
            rh.ray.org_x = o[0], rh.ray.org_y = o[1], rh.ray.org_z = o[2];
            rh.ray.dir_x = d[0], rh.ray.dir_y = d[1], rh.ray.dir_z = d[2];
            rh.ray.tnear = 0.0f, rh.ray.tfar = INFINITY, rh.ray.time = 0.0f, rh.ray.mask = 0xffffffffu;
            rh.ray.id = 0, rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(e.scene, &ctx, &rh);
            hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
    tp = cpu_now() - t0;
    t0 = cpu_now();
    for (p = 0; p < gb->point_count; p++) {
        float o[3];
        int c;
        unsigned k;
        for (c = 0; c < 3; c++)
            o[c] = gb->position[c][p] + 1e-4f * sc->scale * gb->geometric_normal[c][p];
        for (k = 0; k < occ_per_point; k++)
            occl += (unsigned long)occluded(e.scene, o, occ_dirs + 3u * (occ_per_point * p + k));
    }
    to = cpu_now() - t0;
    printf("%-34s %10.3f ms build, primary %.2f Mrays/s (%lu hit), occlusion %.2f Mrays/s (%.1f%% occluded)\n",
           "embree 3 (1 thread)", 1e3 * tb, 1e-6 * cam->width * cam->height / tp, hits,
           1e-6 * (double)occ_per_point * gb->point_count / to, 100.0 * occl / ((double)occ_per_point * gb->point_count + 1e-9));
    dirs = (float *)malloc(sizeof(float) * 3u * rays * (T ? T : 1u));
    if (!dirs) {
        emb_free(&e);
        return;
    }
    for (t = 0; t < T; t++) {
        float a[3] = {L->vertex[0][t], L->vertex[1][t], L->vertex[2][t]}, b[3] = {L->vertex[3][t], L->vertex[4][t], L->vertex[5][t]},
              c[3] = {L->vertex[6][t], L->vertex[7][t], L->vertex[8][t]};
        unsigned r;
        for (r = 0; r < rays; r++) {
            float u1, u2;
            ltc_visibility_stratum(rays, r, &u1, &u2);
            ltc_spherical_triangle_sample(a, b, c, u1, u2, dirs + 3u * (rays * t + r));
        }
    }
    t0 = cpu_now();
    for (p = 0; p < gb->point_count; p++) {
        float o[3], n[3];
        int c;
        for (c = 0; c < 3; c++) {
            n[c] = gb->geometric_normal[c][p];
            o[c] = gb->position[c][p] + 1e-4f * sc->scale * n[c];
        }
        for (t = 0; t < T; t++) {
            float v[3][3], h[3];
            unsigned r, up = 0, open = 0;
            uint8_t f;
            for (c = 0; c < 9; c++)
                v[c / 3][c % 3] = L->vertex[c][t];
            for (c = 0; c < 3; c++)
                h[c] = v[c][0] * n[0] + v[c][1] * n[1] + v[c][2] * n[2];
            if (!(h[0] > 0.0f) && !(h[1] > 0.0f) && !(h[2] > 0.0f)) {
                f = 0;
            } else {
                for (r = 0; r < rays; r++) {
                    const float *d = dirs + 3u * (rays * t + r);
                    if (!(d[0] * n[0] + d[1] * n[1] + d[2] * n[2] > 0.0f))
                        continue;
                    up++;
                    traced++;
                    open += !occluded(e.scene, o, d);
                }
                if (up == 0) {
                    const float *d = h[0] >= h[1] && h[0] >= h[2] ? v[0] : h[1] >= h[2] ? v[1] : v[2];
                    float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), dn[3] = {d[0] / l, d[1] / l, d[2] / l};
                    up = 1;
                    traced++;
                    open = !occluded(e.scene, o, dn);
                }
                f = (uint8_t)((255u * open + up / 2u) / up);
            }
            diff += core_fraction && f != core_fraction[(size_t)p * T + t];
        }
    }
    tv = cpu_now() - t0;
    printf("visibility %zu tris, %u rays, %-21s %9.1f ms cpu  %7.2f Mrays/s cpu  (%zu rays; %zu of %zu fractions differ "
           "from the core's): the core's occluder map %.2fx, its BVH rays %.2fx Embree's speed\n",
           T, rays, "embree rtcOccluded1", 1e3 * tv, 1e-6 * (double)traced / tv, traced, diff,
           (size_t)gb->point_count * T, tv / core_cpu, tv / core_ref_cpu);
    free(dirs);
    emb_free(&e);
}
