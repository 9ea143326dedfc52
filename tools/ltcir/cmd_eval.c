/* ltcir eval -- compare rendered frames with a dataset's reference frames (ltcir/metrics.h): per frame and on
 * average, PSNR, sRGB PSNR, SSIM and the scale-aligned PSNR, on object pixels (reference coverage >= 0.99)
 * and on the whole frame, and the Stanford-ORB benchmark's PSNR-H, PSNR-L and SSIM, raw and with its per-image
 * exposure alignment. A predicted frame is PRED/<file_path>.exr. The reference is a transforms JSON or a COLMAP
 * model (tools/common/tool_dataset.h), its frames read one at a time; a reference frame without alpha takes its mask
 * (if it has one) as its coverage. Mismatched sizes and missing frames are errors naming the frame. --sheet is a
 * lone output (tools/common/tool_outputs.h): never one of the files read, and over a file ltcir did not write only
 * with --force. --ring and --mesh add the PSNR of the silhouette ring, metal and dielectric pixels and incidence
 * angles (eval_split.h). */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "commands.h"
#include "eval_split.h"
#include "ltcir/ltcir.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "tool_args.h"
#include "tool_dataset.h"
#include "tool_images.h"

#define PROG "ltcir eval"

typedef struct frame_result {
    ltc_image_metrics object, full;
    ltc_image_metrics_orb orb;
} frame_result;

static void json_number(double v)
{
    if (v == v && !isinf(v))
        printf("%.6g", v);
    else
        printf("null"); /* JSON has no inf / NaN: an exact match (PSNR +inf) or no pixel */
}

static void print_text(const char *name, const frame_result *r)
{
    printf("%-24s %9.3f %9.3f %7.4f %9.3f | %9.3f %7.4f %9.3f  %8zu | %8.3f %8.3f %7.4f | %8.3f %8.3f %7.4f\n",
           tool_esc(name), r->object.psnr, r->object.psnr_srgb, r->object.ssim, r->object.psnr_scaled, r->full.psnr,
           r->full.ssim, r->full.psnr_scaled, r->object.pixels, r->orb.psnr_h, r->orb.psnr_l, r->orb.ssim,
           r->orb.psnr_h_aligned, r->orb.psnr_l_aligned, r->orb.ssim_aligned);
}

/* {"psnr": .., "psnr_srgb": .., "ssim": .., "psnr_scaled": ..} of one pixel set */
static void print_json_metrics(const ltc_image_metrics *m)
{
    printf("{\"psnr\": ");
    json_number(m->psnr);
    printf(", \"psnr_srgb\": ");
    json_number(m->psnr_srgb);
    printf(", \"ssim\": ");
    json_number(m->ssim);
    printf(", \"psnr_scaled\": ");
    json_number(m->psnr_scaled);
    printf("}");
}

static void print_json(const char *name, const frame_result *r, int last)
{
    printf("    {\"frame\": ");
    tool_print_json_string(stdout, name);
    printf(", \"object_pixels\": %zu, \"object\": ", r->object.pixels);
    print_json_metrics(&r->object);
    printf(", \"full\": ");
    print_json_metrics(&r->full);
    printf(", \"orb\": {\"pixels\": %zu, \"psnr_h\": ", r->orb.pixels);
    json_number(r->orb.psnr_h);
    printf(", \"psnr_l\": ");
    json_number(r->orb.psnr_l);
    printf(", \"ssim\": ");
    json_number(r->orb.ssim);
    printf(", \"psnr_h_aligned\": ");
    json_number(r->orb.psnr_h_aligned);
    printf(", \"psnr_l_aligned\": ");
    json_number(r->orb.psnr_l_aligned);
    printf(", \"ssim_aligned\": ");
    json_number(r->orb.ssim_aligned);
    printf("}}%s\n", last ? "" : ",");
}

/* the mean of a metric over frames, skipping frames where it is NaN (no pixel); +inf stays +inf */
static double mean_of(const frame_result *r, uint32_t n, size_t offset)
{
    double s = 0.0;
    uint32_t k, used = 0;
    for (k = 0; k < n; k++) {
        double v = *(const double *)((const char *)&r[k] + offset);
        if (v == v)
            s += v, used++;
    }
    return used ? s / used : NAN;
}

/* the predicted frame's path as ltcir render names it (tools/common/tool_images.c): PRED/<file_path> with .exr (a
 * .png or .exr extension replaced; a COLMAP image r_000.jpg is r_000.jpg.exr) */
static void pred_path(const char *pred_dir, const char *name, char *path, size_t size)
{
    static const char *const exts[] = {".png", ".exr"};
    size_t n, k;
    while (name[0] == '.' && name[1] == '/')
        name += 2;
    snprintf(path, size, "%s/%s", pred_dir, name);
    n = strlen(path);
    for (k = 0; k < sizeof exts / sizeof exts[0]; k++) {
        size_t e = strlen(exts[k]);
        if (n > e && !strcmp(path + n - e, exts[k])) {
            path[n - e] = '\0';
            break;
        }
    }
    n = strlen(path);
    snprintf(path + n, size - n, ".exr");
}

/* the reference as ltc_image_compare reads it: its alpha is the coverage; a frame without alpha that has a mask
 * gets the mask as its alpha (in `rgba`, heap) */
static const ltc_image *with_coverage(const ltc_frame *fr, ltc_image *rgba)
{
    size_t p, n = (size_t)fr->image.width * fr->image.height;
    int k;
    if (fr->image.channels >= 4 || !fr->mask.data)
        return &fr->image;
    *rgba = fr->image;
    rgba->channels = 4;
    rgba->data = (float *)malloc(n * 4u * sizeof(float));
    if (!rgba->data)
        return NULL;
    for (p = 0; p < n; p++) {
        for (k = 0; k < 3; k++)
            rgba->data[4u * p + (size_t)k] = fr->image.data[p * fr->image.channels + (size_t)(k < (int)fr->image.channels ? k : 0)];
        rgba->data[4u * p + 3u] = fr->mask.data[p * fr->mask.channels];
    }
    return rgba;
}

int cmd_eval(int argc, char **argv)
{
    const char *pred_dir = NULL, *ref_path = NULL, *sheet_path = NULL;
    int json = 0, force = 0, rc = 1;
    double coverage_min = 0.99, error_scale = 0.1;
    tool_sheet sheet;
    ltc_registry reg;
    ltc_error err;
    ltc_asset pred;
    ltc_load_options lo;
    tool_arena data, scratch, pa;
    tool_dataset_args da;
    tool_dataset ref;
    frame_result *res = NULL, mean;
    uint32_t f, W, H;
    tool_outputs outs;
    const char *split_mesh = NULL;
    unsigned long split_ring = 0;
    eval_split split;
    eval_split_frame *split_res = NULL;
    tool_arena split_scratch;
    tool_opt opts[] = {
        TOOL_OPTION("--pred", "DIR", TOOL_OPT_STRING, &pred_dir, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the rendered frames: DIR/<file_path>.exr for every frame of --ref"),
        TOOL_OPTION("--ref", "transforms.json|MODEL", TOOL_OPT_STRING, &ref_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the reference dataset, a transforms JSON or a COLMAP model (its frames' A channel is the coverage, "
                    "or their masks without one)"),
        TOOL_DATASET_ROWS(&da),
        TOOL_REAL("--object-coverage", "C", &coverage_min, 0.0, 1.0, "object pixels: reference coverage >= C"),
        TOOL_FLAG("--json", &json, "print JSON instead of the table"),
        TOOL_STRING("--sheet", "FILE.png", &sheet_path,
                    "a contact sheet, a row per frame: reference | prediction | error heat map"),
        TOOL_REAL_ABOVE("--error-scale", "E", &error_scale, 0.0, "the heat map's white: a mean absolute error of E"),
        TOOL_FLAG("--force", &force, "--sheet may replace a file ltcir did not write (never an input)"),
        TOOL_OPTION("--ring", "N", TOOL_OPT_UINT, &split_ring, 1.0, 64.0, 0u, TOOL_OPT_NO_DEFAULT, 0,
                    "also the PSNR of the ring (the object pixels within N pixels of a pixel that is not one) and "
                    "of the interior (the others)"),
        TOOL_STRING("--mesh", "M.glb", &split_mesh,
                    "also the PSNR of metal (metallic >= 0.5) and dielectric pixels and per incidence angle, from "
                    "this mesh's material and normals seen through each frame's camera (the ray through the pixel "
                    "centre)"),
    };
    tool_cmd c = TOOL_CMD(PROG,
                          "PSNR (linear values clamped to [0, 1]), sRGB PSNR, SSIM and the scale-aligned PSNR (per-"
                          "channel least-squares scale, printed beside the raw PSNR, never instead of it) of each "
                          "frame against the dataset's, on object pixels and on the whole frame, and the Stanford-ORB "
                          "benchmark's PSNR-H (HDR), PSNR-L (tone-mapped LDR) and SSIM on its eroded object mask, raw "
                          "and with its per-image exposure (scale) alignment, and their means (docs/conventions.md, "
                          "\"Metrics\").",
                          opts);
    tool_dataset_args_init(&da);
    memset(&ref, 0, sizeof ref);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    if (tool_dataset_args_check(&c, &da))
        return 2;
    rc = 1;
    memset(&scratch, 0, sizeof scratch);
    memset(&pa, 0, sizeof pa);
    memset(&split_scratch, 0, sizeof split_scratch);
    memset(&sheet, 0, sizeof sheet);
    if (sheet_path && tool_out_file(PROG, sheet_path)) /* before any work; the full check once the inputs are known */
        return 1;
    tool_outputs_init(&outs, PROG, force);
    ltc_error_clear(&err);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, PROG ": plugins: %s\n", err.message);
        return 1;
    }
    if (tool_arena_init(&data, (size_t)64 << 20)) /* the reference's cameras and names */
        return 1;
    if (tool_dataset_load(&ref, &outs, &reg, PROG, ref_path, &da, 1, &data.arena))
        goto out;
    if (sheet_path && tool_outputs_claim(&outs, sheet_path, "--sheet")) /* not over the reference, its frames */
        goto out;
    if (tool_dataset_measure(&ref, PROG, NULL))
        goto out;
    W = ref.ds.frames[0].camera.width;
    H = ref.ds.frames[0].camera.height;
    if (ref.ds.width == 0) {
        fprintf(stderr, PROG ": %s: the frames differ in size\n", tool_esc(ref_path));
        goto out;
    }
    if (sheet_path && tool_sheet_init_grid(&sheet, 3, 3u * ref.ds.frame_count, W, H))
        goto out;
    res = (frame_result *)calloc(ref.ds.frame_count, sizeof *res);
    {
        size_t sb = ltc_image_compare_bytes(W, H), so = ltc_image_compare_orb_bytes(W, H);
        if (!res || tool_arena_init(&scratch, (sb > so ? sb : so) + 64u) ||
            tool_arena_init(&pa, 2u * ltc_image_bytes(W, H, 4) + ((size_t)64 << 20))) /* one prediction */
            goto out;
    }
    if ((split_ring || split_mesh) &&
        eval_split_setup(PROG, &outs, &reg, split_mesh, (unsigned)split_ring, &ref.ds, &data, &split_scratch, &split,
                         &split_res))
        goto out;
    memset(&lo, 0, sizeof lo);
    lo.registry = &reg;
    for (f = 0; f < ref.ds.frame_count; f++) {
        ltc_frame fr;
        ltc_image rgba;
        const ltc_image *rimg;
        char path[4200];
        memset(&rgba, 0, sizeof rgba);
        if (tool_dataset_frame(&ref, PROG, f, &fr))
            goto out;
        pred_path(pred_dir, fr.file_path, path, sizeof path);
        ltc_arena_reset(&pa.arena);
        ltc_error_clear(&err);
        if (tool_outputs_load(&outs, &reg, path, &lo, &pa.arena, &pred, &err) != LTC_OK ||
            pred.kind != LTC_ASSET_IMAGE) {
            fprintf(stderr, PROG ": frame %u (%s): %s\n", f, tool_esc(fr.file_path),
                    err.message[0] ? tool_esc(err.message) : "the prediction is not an image");
            goto out;
        }
        if (pred.image.width != fr.image.width || pred.image.height != fr.image.height) {
            fprintf(stderr, PROG ": frame %u (%s): %s is %ux%u, the reference %ux%u\n", f, tool_esc(fr.file_path),
                    tool_esc(path), pred.image.width, pred.image.height, fr.image.width, fr.image.height);
            goto out;
        }
        if (!(rimg = with_coverage(&fr, &rgba))) {
            fprintf(stderr, PROG ": out of memory\n");
            goto out;
        }
        if (ltc_image_compare(&pred.image, rimg, (float)coverage_min, &scratch.arena, &res[f].object, &err) != LTC_OK ||
            ltc_image_compare(&pred.image, rimg, 0.0f, &scratch.arena, &res[f].full, &err) != LTC_OK ||
            ltc_image_compare_orb(&pred.image, rimg, NULL, &scratch.arena, &res[f].orb, &err) != LTC_OK) {
            fprintf(stderr, PROG ": frame %u (%s): %s\n", f, tool_esc(fr.file_path), tool_esc(err.message));
            free(rgba.data);
            goto out;
        }
        if (res[f].full.ref_nonfinite) { /* a measurement against NaN is none */
            fprintf(stderr, PROG ": frame %u (%s): the reference holds %zu NaN/Inf samples: not a reference\n", f,
                    tool_esc(fr.file_path), res[f].full.ref_nonfinite);
            free(rgba.data);
            goto out;
        }
        if (split_res && eval_split_compute(&split, &pred.image, rimg, &fr.camera, (float)coverage_min, fr.file_path,
                                            &split_scratch.arena, &split_res[f])) {
            free(rgba.data);
            goto out;
        }
        if (sheet_path) {
            tool_sheet_put(&sheet, 3u * f, rimg);
            tool_sheet_put(&sheet, 3u * f + 1u, &pred.image);
            tool_sheet_put_error(&sheet, 3u * f + 2u, &pred.image, rimg, (float)error_scale);
        }
        free(rgba.data);
        if (res[f].object.nonfinite)
            fprintf(stderr, PROG ": note: frame %u (%s): %zu NaN/Inf predicted samples compared as 0\n", f,
                    tool_esc(fr.file_path), res[f].object.nonfinite);
    }
    memset(&mean, 0, sizeof mean);
#define MEAN(field) mean.field = mean_of(res, ref.ds.frame_count, offsetof(frame_result, field))
    MEAN(object.psnr);
    MEAN(object.psnr_srgb);
    MEAN(object.ssim);
    MEAN(object.psnr_scaled);
    MEAN(full.psnr);
    MEAN(full.psnr_srgb);
    MEAN(full.ssim);
    MEAN(full.psnr_scaled);
    MEAN(orb.psnr_h);
    MEAN(orb.psnr_l);
    MEAN(orb.ssim);
    MEAN(orb.psnr_h_aligned);
    MEAN(orb.psnr_l_aligned);
    MEAN(orb.ssim_aligned);
#undef MEAN
    for (f = 0; f < ref.ds.frame_count; f++) {
        mean.object.pixels += res[f].object.pixels;
        mean.orb.pixels += res[f].orb.pixels;
    }
    if (mean.object.pixels == 0 && coverage_min > 0.0) {
        fprintf(stderr, PROG ": %s: no reference frame has an object pixel (alpha >= %g): nothing to measure\n",
                tool_esc(ref_path), coverage_min);
        goto out;
    }
    if (json) {
        printf("{\n  \"reference\": ");
        tool_print_json_string(stdout, ref_path);
        printf(",\n  \"prediction\": ");
        tool_print_json_string(stdout, pred_dir);
        printf(",\n  \"object_coverage\": %g,\n  \"frames\": [\n", coverage_min);
        for (f = 0; f < ref.ds.frame_count; f++)
            print_json(ref.ds.frames[f].file_path, &res[f], f + 1 == ref.ds.frame_count);
        printf("  ],\n  \"mean\":\n");
        print_json("mean", &mean, 1);
        if (split_res)
            eval_split_print_json(&split, split_res, &ref.ds);
        printf("}\n");
    } else {
        printf("%-24s %9s %9s %7s %9s | %9s %7s %9s  %8s | %8s %8s %7s | %8s %8s %7s\n", "frame", "psnr", "psnr_srgb",
               "ssim", "psnr_scl", "full_psnr", "f_ssim", "f_psnr_sc", "object_pixels", "orb_psnr_h", "orb_psnr_l",
               "orb_ssim", "aligned_h", "aligned_l", "al_ssim");
        for (f = 0; f < ref.ds.frame_count; f++)
            print_text(ref.ds.frames[f].file_path, &res[f]);
        print_text("mean", &mean);
        if (split_res)
            eval_split_print_text(&split, split_res, &ref.ds);
    }
    if (sheet_path && tool_sheet_write(&outs, &reg, &sheet, sheet_path))
        goto out;
    rc = 0;
out:
    tool_sheet_free(&sheet);
    free(res);
    free(split_res);
    if (split_scratch.block)
        tool_arena_free(&split_scratch);
    if (scratch.block)
        tool_arena_free(&scratch);
    if (pa.block)
        tool_arena_free(&pa);
    tool_dataset_free(&ref);
    tool_arena_free(&data);
    tool_outputs_free(&outs);
    return rc;
}
