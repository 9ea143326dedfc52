/* tools/ltcir/eval_split.c -- ltcir eval --ring N / --mesh M.glb: PSNR per pixel class (eval_split.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eval_split.h"

static size_t cost_add(size_t off, size_t bytes)
{
    size_t c = ltc_arena_cost(off, bytes, 0);
    return c == SIZE_MAX || c > SIZE_MAX - off ? SIZE_MAX : off + c;
}

size_t eval_split_bytes(const eval_split *s, uint32_t width, uint32_t height)
{
    size_t px = (size_t)width * height, off = cost_add(0, px);
    if (s->scene && off != SIZE_MAX)
        off = cost_add(off, px);
    if (s->scene && off != SIZE_MAX)
        off = cost_add(off, px);
    if (s->scene && off != SIZE_MAX) {
        size_t g = ltc_gbuffer_bytes(width, height, 1);
        size_t c = g == SIZE_MAX ? SIZE_MAX : ltc_arena_cost(off, g, LTC_ARENA_BASE_ALIGN);
        off = c == SIZE_MAX || c > SIZE_MAX - off ? SIZE_MAX : off + c;
    }
    return off;
}

int eval_split_setup(const char *prog, tool_outputs *outs, const ltc_registry *reg, const char *mesh_path,
                     unsigned ring, const ltc_dataset *ds, tool_arena *data, tool_arena *scratch, eval_split *s,
                     eval_split_frame **results)
{
    ltc_load_options lo;
    ltc_asset mesh;
    ltc_error err;
    size_t bytes;
    memset(s, 0, sizeof *s);
    *results = NULL;
    s->ring = ring;
    ltc_error_clear(&err);
    if (mesh_path) {
        memset(&lo, 0, sizeof lo);
        lo.registry = reg;
        lo.flags = LTC_LOAD_REQUIRE_TRIANGLES;
        if (tool_arena_reserve(data, tool_load_bytes(reg, mesh_path, &lo)))
            return 1;
        if (tool_outputs_load(outs, reg, mesh_path, &lo, &data->arena, &mesh, &err) != LTC_OK ||
            mesh.kind != LTC_ASSET_MESH) {
            fprintf(stderr, "%s: --mesh %s: %s\n", prog, tool_esc(mesh_path),
                    err.message[0] ? tool_esc(err.message) : "not a mesh");
            return 1;
        }
        s->mesh = mesh.mesh;
        if (tool_arena_room(data, ltc_scene_bytes(&s->mesh), &err) != LTC_OK ||
            ltc_scene_build(&s->storage, &s->mesh, &data->arena, &err) != LTC_OK) {
            fprintf(stderr, "%s: --mesh %s: %s\n", prog, tool_esc(mesh_path), tool_esc(err.message));
            return 1;
        }
        s->scene = &s->storage;
    }
    bytes = eval_split_bytes(s, ds->width, ds->height);
    if (bytes == SIZE_MAX) {
        fprintf(stderr, "%s: the split: a %ux%u frame is too large\n", prog, ds->width, ds->height);
        return 1;
    }
    *results = (eval_split_frame *)calloc(ds->frame_count ? ds->frame_count : 1u, sizeof **results);
    if (!*results) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return 1;
    }
    if (tool_arena_init(scratch, bytes + LTC_ARENA_BASE_ALIGN)) {
        free(*results);
        *results = NULL;
        return 1;
    }
    return 0;
}

static float clamp01(float x)
{
    if (!(x - x == 0.0f)) /* NaN / Inf: compared as 0 (docs/conventions.md, "Metrics") */
        return 0.0f;
    return x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x;
}

/* 1 when an object pixel within r (Euclidean, pixel centres) of (i, j) is not an object pixel */
static int in_ring(const unsigned char *obj, uint32_t w, uint32_t h, uint32_t i, uint32_t j, unsigned r)
{
    long di, dj, rr = (long)r * (long)r;
    for (di = -(long)r; di <= (long)r; di++) {
        long y = (long)i + di;
        if (y < 0 || y >= (long)h)
            continue;
        for (dj = -(long)r; dj <= (long)r; dj++) {
            long x = (long)j + dj;
            if (x < 0 || x >= (long)w || di * di + dj * dj > rr)
                continue;
            if (!obj[(size_t)y * w + (size_t)x])
                return 1;
        }
    }
    return 0;
}

int eval_split_compute(const eval_split *s, const ltc_image *pred, const ltc_image *ref, const ltc_camera *camera,
                       float coverage_min, const char *frame_name, ltc_arena *arena, eval_split_frame *out)
{
    const uint32_t w = ref->width, h = ref->height;
    const size_t px = (size_t)w * h;
    ltc_arena_mark mark = ltc_arena_save(arena);
    unsigned char *obj = NULL, *mat = NULL, *bin = NULL; /* mat: 0 none, 1 metal, 2 dielectric */
    ltc_gbuffer gb;
    ltc_error err;
    ltc_status st;
    size_t p;
    uint32_t i, j, k;
    memset(out, 0, sizeof *out);
    ltc_error_clear(&err);
    if (pred->width != w || pred->height != h || pred->channels < 3 || ref->channels < 3) {
        fprintf(stderr, "ltcir eval: frame %s: the split needs RGB images of one size\n", tool_esc(frame_name));
        return 1;
    }
    st = ltc_arena_alloc_array(arena, px, 1, 0, (void **)&obj);
    if (st == LTC_OK && s->scene)
        st = ltc_arena_alloc_array(arena, px, 1, 0, (void **)&mat);
    if (st == LTC_OK && s->scene)
        st = ltc_arena_alloc_array(arena, px, 1, 0, (void **)&bin);
    if (st == LTC_OK && s->scene) {
        st = ltc_gbuffer_render(&gb, s->scene, camera, 1, NULL, arena, &err);
        if (st != LTC_OK) {
            fprintf(stderr, "ltcir eval: frame %s: the material split's G-buffer: %s\n", tool_esc(frame_name),
                    tool_esc(err.message));
            ltc_arena_rewind(arena, mark);
            return 1;
        }
        if (gb.width != w || gb.height != h) {
            fprintf(stderr, "ltcir eval: frame %s: the camera is %ux%u, the frame %ux%u\n", tool_esc(frame_name),
                    gb.width, gb.height, w, h);
            ltc_arena_rewind(arena, mark);
            return 1;
        }
        memset(mat, 0, px);
        for (k = 0; k < gb.point_count; k++) {
            double c = (double)gb.normal[0][k] * gb.view[0][k] + (double)gb.normal[1][k] * gb.view[1][k] +
                       (double)gb.normal[2][k] * gb.view[2][k];
            int b = (int)(acos(c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c) * (180.0 / 3.14159265358979323846) / 10.0);
            mat[gb.pixel[k]] = gb.metallic[k] >= 0.5f ? 1u : 2u;
            bin[gb.pixel[k]] = (unsigned char)(b < 0 ? 0 : b >= EVAL_ANGLE_BINS ? EVAL_ANGLE_BINS - 1 : b);
        }
    }
    if (st != LTC_OK) {
        fprintf(stderr, "ltcir eval: frame %s: the split's %zu scratch bytes: %s\n", tool_esc(frame_name),
                eval_split_bytes(s, w, h), ltc_status_str(st));
        ltc_arena_rewind(arena, mark);
        return 1;
    }
    for (p = 0; p < px; p++) /* object pixels, as ltc_image_compare selects them */
        obj[p] = ref->channels < 4 || coverage_min <= 0.0f || ref->data[p * ref->channels + 3] >= coverage_min;
    for (i = 0; i < h; i++) {
        for (j = 0; j < w; j++) {
            int region, m;
            double e = 0.0;
            p = (size_t)i * w + j;
            if (!obj[p])
                continue;
            for (k = 0; k < 3; k++) {
                double d = (double)clamp01(pred->data[p * pred->channels + k]) -
                           (double)clamp01(ref->data[p * ref->channels + k]);
                e += d * d;
            }
            region = s->ring && in_ring(obj, w, h, i, j, s->ring) ? EVAL_REGION_RING : EVAL_REGION_INTERIOR;
            m = mat ? mat[p] : 0;
            out->sse[EVAL_REGION_OBJECT][EVAL_MATERIAL_ANY] += e;
            out->pixels[EVAL_REGION_OBJECT][EVAL_MATERIAL_ANY]++;
            out->sse[region][EVAL_MATERIAL_ANY] += e;
            out->pixels[region][EVAL_MATERIAL_ANY]++;
            if (m) {
                int b = bin[p];
                out->angle_sse[b][EVAL_MATERIAL_ANY] += e;
                out->angle_pixels[b][EVAL_MATERIAL_ANY]++;
                out->angle_sse[b][m] += e;
                out->angle_pixels[b][m]++;
                out->sse[EVAL_REGION_OBJECT][m] += e;
                out->pixels[EVAL_REGION_OBJECT][m]++;
                out->sse[region][m] += e;
                out->pixels[region][m]++;
            }
        }
    }
    ltc_arena_rewind(arena, mark);
    return 0;
}

/* 10 log10(1 / MSE) of n pixels' summed squared error (three channels each) */
static double psnr_of(double sse, size_t n)
{
    double mse;
    if (n == 0)
        return NAN;
    mse = sse / (3.0 * (double)n);
    return mse > 0.0 ? -10.0 * log10(mse) : INFINITY;
}

double eval_split_psnr(const eval_split_frame *r, int region, int material)
{
    return psnr_of(r->sse[region][material], r->pixels[region][material]);
}

/* the classes printed: regions (object only with --mesh; ring and interior with --ring) x materials (any; metal
 * and dielectric with --mesh) */
static int shown(const eval_split *s, int region, int material)
{
    if (region == EVAL_REGION_OBJECT && material == EVAL_MATERIAL_ANY)
        return 0; /* the eval's own table has it */
    if (region != EVAL_REGION_OBJECT && !s->ring)
        return 0;
    return material == EVAL_MATERIAL_ANY || s->scene != NULL;
}

static const char *const region_names[EVAL_REGIONS] = {"object", "ring", "interior"};
static const char *const material_names[EVAL_MATERIALS] = {"", "metal", "dielectric"};

static void class_name(int region, int material, char *buf, size_t size)
{
    if (material == EVAL_MATERIAL_ANY)
        snprintf(buf, size, "%s", region_names[region]);
    else
        snprintf(buf, size, "%s_%s", region_names[region], material_names[material]);
}

/* the mean over frames of one class's PSNR, skipping frames without its pixels */
static double mean_psnr(const eval_split_frame *r, uint32_t n, int region, int material)
{
    double sum = 0.0;
    uint32_t f, used = 0;
    for (f = 0; f < n; f++) {
        double v = eval_split_psnr(&r[f], region, material);
        if (v == v)
            sum += v, used++;
    }
    return used ? sum / used : NAN;
}

static size_t total_pixels(const eval_split_frame *r, uint32_t n, int region, int material)
{
    size_t t = 0;
    uint32_t f;
    for (f = 0; f < n; f++)
        t += r[f].pixels[region][material];
    return t;
}

/* frame f's PSNR of a class and its pixels; f = the frame count: the mean over frames and the total */
static double class_value(const eval_split_frame *r, const ltc_dataset *ds, uint32_t f, int region, int material,
                          size_t *pixels)
{
    if (f < ds->frame_count) {
        *pixels = r[f].pixels[region][material];
        return eval_split_psnr(&r[f], region, material);
    }
    *pixels = total_pixels(r, ds->frame_count, region, material);
    return mean_psnr(r, ds->frame_count, region, material);
}

static void json_number(double v)
{
    if (v == v && !isinf(v))
        printf("%.6g", v);
    else
        printf("null"); /* JSON has no inf / NaN */
}

/* frame f's classes (f = the frame count: the mean), as a table row or a JSON object */
static void print_frame(const eval_split *s, const eval_split_frame *r, const ltc_dataset *ds, uint32_t f, int json)
{
    const char *name = f < ds->frame_count ? ds->frames[f].file_path : "mean";
    char cls[32];
    int reg, m;
    if (json) {
        printf("{\"frame\": ");
        tool_print_json_string(stdout, name);
    } else {
        printf("%-24s", tool_esc(name));
    }
    for (reg = 0; reg < EVAL_REGIONS; reg++)
        for (m = 0; m < EVAL_MATERIALS; m++) {
            size_t np;
            double v;
            if (!shown(s, reg, m))
                continue;
            v = class_value(r, ds, f, reg, m, &np);
            if (!json) {
                printf(" %9.3f (%7zu)", v, np);
                continue;
            }
            class_name(reg, m, cls, sizeof cls);
            printf(", \"%s\": {\"psnr\": ", cls);
            json_number(v);
            printf(", \"pixels\": %zu}", np);
        }
    if (json)
        printf("}");
}

void eval_split_print_text(const eval_split *s, const eval_split_frame *r, const ltc_dataset *ds)
{
    int reg, m;
    uint32_t f;
    char name[32];
    printf("\nPSNR per pixel class");
    if (s->ring)
        printf(" (ring: object pixels within %u pixels of the silhouette)", s->ring);
    if (s->scene)
        printf(" (metal: metallic >= 0.5 at the pixel centre)");
    printf("\n%-24s", "frame");
    for (reg = 0; reg < EVAL_REGIONS; reg++)
        for (m = 0; m < EVAL_MATERIALS; m++)
            if (shown(s, reg, m)) {
                class_name(reg, m, name, sizeof name);
                printf(" %19s", name);
            }
    printf("\n");
    for (f = 0; f <= ds->frame_count; f++) {
        print_frame(s, r, ds, f, 0);
        printf("\n");
    }
    if (s->scene) {
        printf("\nPSNR per incidence angle of the pixel's point (all frames' pixels pooled)\n%-12s %19s %19s %19s\n",
               "theta", "any", "metal", "dielectric");
        for (reg = 0; reg < EVAL_ANGLE_BINS; reg++) {
            char lab[16];
            snprintf(lab, sizeof lab, "%d-%d", 10 * reg, 10 * (reg + 1));
            printf("%-12s", lab);
            for (m = 0; m < EVAL_MATERIALS; m++) {
                double sse = 0.0;
                size_t np = 0;
                for (f = 0; f < ds->frame_count; f++)
                    sse += r[f].angle_sse[reg][m], np += r[f].angle_pixels[reg][m];
                printf(" %9.3f (%7zu)", psnr_of(sse, np), np);
            }
            printf("\n");
        }
    }
}

void eval_split_print_json(const eval_split *s, const eval_split_frame *r, const ltc_dataset *ds)
{
    uint32_t f;
    printf(",\n  \"split\": {\"ring\": %u, \"materials\": %s, \"frames\": [\n", s->ring, s->scene ? "true" : "false");
    for (f = 0; f < ds->frame_count; f++) {
        printf("    ");
        print_frame(s, r, ds, f, 1);
        printf("%s\n", f + 1 < ds->frame_count ? "," : "");
    }
    printf("  ],\n  \"mean\": ");
    print_frame(s, r, ds, ds->frame_count, 1);
    printf("}");
}
