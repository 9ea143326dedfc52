/* ltcir eval -- compare rendered frames with a dataset's reference frames (ltcir/metrics.h): per frame and on
 * average, PSNR, sRGB PSNR, SSIM and the scale-aligned PSNR, on object pixels (reference coverage >= 0.99)
 * and on the whole frame. A predicted frame is PRED/<file_path>.exr. Mismatched sizes and missing frames are
 * errors naming the frame. --sheet is a lone output (tools/common/tool_outputs.h): never one of the files read,
 * and over a file ltcir did not write only with --force. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/ltcir.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "tool_args.h"
#include "tool_images.h"
#include "eval_split.h"

#define PROG "ltcir eval"

typedef struct frame_result {
    ltc_image_metrics object, full;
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
    printf("%-24s %9.3f %9.3f %7.4f %9.3f | %9.3f %7.4f %9.3f  %zu\n", tool_esc(name), r->object.psnr, r->object.psnr_srgb,
           r->object.ssim, r->object.psnr_scaled, r->full.psnr, r->full.ssim, r->full.psnr_scaled, r->object.pixels);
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
    printf("}%s\n", last ? "" : ",");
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

int cmd_eval(int argc, char **argv)
{
    const char *pred_dir = NULL, *ref_path = NULL, *sheet_path = NULL;
    int json = 0, force = 0, rc = 1;
    double coverage_min = 0.99, error_scale = 0.1;
    tool_sheet sheet;
    ltc_registry reg;
    ltc_error err;
    ltc_asset ref, pred;
    ltc_load_options lo;
    tool_arena data, scratch;
    frame_result *res = NULL, mean;
    uint32_t f;
    tool_outputs outs;
    const char *split_mesh = NULL;
    unsigned long split_ring = 0;
    eval_split split;
    eval_split_frame *split_res = NULL;
    tool_arena split_scratch;
    tool_opt opts[] = {
        TOOL_OPTION("--pred", "DIR", TOOL_OPT_STRING, &pred_dir, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the rendered frames: DIR/<file_path>.exr for every frame of --ref"),
        TOOL_OPTION("--ref", "transforms.json", TOOL_OPT_STRING, &ref_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the reference dataset (its frames' A channel is the coverage)"),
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
                          "frame against the dataset's, on object pixels and on the whole frame, and their means "
                          "(docs/conventions.md, \"Metrics\").",
                          opts);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    rc = 1;
    memset(&scratch, 0, sizeof scratch);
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
    if (tool_arena_init(&data, tool_load_bytes(&reg, ref_path, NULL))) /* then a block for the frames' (below) */
        return 1;
    tool_outputs_input(&outs, ref_path); /* whatever happens to its loading */
    memset(&lo, 0, sizeof lo);
    lo.registry = &reg;
    if (tool_outputs_load(&outs, &reg, ref_path, &lo, &data.arena, &ref, &err) != LTC_OK ||
        ref.kind != LTC_ASSET_DATASET) {
        fprintf(stderr, PROG ": %s: %s\n", tool_esc(ref_path),
                ref.kind != LTC_ASSET_DATASET && err.message[0] == '\0' ? "not a dataset" : tool_esc(err.message));
        goto out;
    }
    if (sheet_path && tool_outputs_claim(&outs, sheet_path, "--sheet")) /* not over the reference, its frames */
        goto out;
    if (ref.dataset.frame_count == 0) {
        fprintf(stderr, PROG ": %s: no frames\n", ref_path);
        goto out;
    }
    if (sheet_path && tool_sheet_init_grid(&sheet, 3, 3u * ref.dataset.frame_count, ref.dataset.width,
                                           ref.dataset.height))
        goto out;
    res = (frame_result *)calloc(ref.dataset.frame_count, sizeof *res);
    if (!res || tool_arena_init(&scratch, ltc_image_compare_bytes(ref.dataset.width, ref.dataset.height) + 64u))
        goto out;
    if ((split_ring || split_mesh) &&
        eval_split_setup(PROG, &outs, &reg, split_mesh, (unsigned)split_ring, &ref.dataset, &data, &split_scratch,
                         &split, &split_res))
        goto out;
    for (f = 0; f < ref.dataset.frame_count; f++) {
        const ltc_frame *fr = &ref.dataset.frames[f];
        char path[4200];
        const char *name = fr->file_path;
        size_t n;
        ltc_arena_mark mk = ltc_arena_save(&data.arena);
        while (name[0] == '.' && name[1] == '/')
            name += 2;
        snprintf(path, sizeof path, "%s/%s", pred_dir, name);
        n = strlen(path);
        if (!(n > 4 && (!strcmp(path + n - 4, ".exr") || !strcmp(path + n - 4, ".png"))))
            snprintf(path + n, sizeof path - n, ".exr");
        else if (!strcmp(path + n - 4, ".png"))
            memcpy(path + n - 4, ".exr", 4);
        if (tool_arena_reserve(&data, tool_load_bytes(&reg, path, &lo))) /* one frame at a time: rewound below */
            goto out;
        mk = ltc_arena_save(&data.arena);
        ltc_error_clear(&err);
        if (tool_outputs_load(&outs, &reg, path, &lo, &data.arena, &pred, &err) != LTC_OK ||
            pred.kind != LTC_ASSET_IMAGE) {
            fprintf(stderr, PROG ": frame %u (%s): %s\n", f, tool_esc(fr->file_path),
                    err.message[0] ? tool_esc(err.message) : "the prediction is not an image");
            goto out;
        }
        if (pred.image.width != fr->image.width || pred.image.height != fr->image.height) {
            fprintf(stderr, PROG ": frame %u (%s): %s is %ux%u, the reference %ux%u\n", f, tool_esc(fr->file_path),
                    tool_esc(path), pred.image.width, pred.image.height, fr->image.width, fr->image.height);
            goto out;
        }
        if (ltc_image_compare(&pred.image, &fr->image, (float)coverage_min, &scratch.arena, &res[f].object, &err) !=
                LTC_OK ||
            ltc_image_compare(&pred.image, &fr->image, 0.0f, &scratch.arena, &res[f].full, &err) != LTC_OK) {
            fprintf(stderr, PROG ": frame %u (%s): %s\n", f, tool_esc(fr->file_path), tool_esc(err.message));
            goto out;
        }
        if (res[f].full.ref_nonfinite) { /* a measurement against NaN is none */
            fprintf(stderr, PROG ": frame %u (%s): the reference holds %zu NaN/Inf samples: not a reference\n", f,
                    tool_esc(fr->file_path), res[f].full.ref_nonfinite);
            goto out;
        }
        if (sheet_path) {
            tool_sheet_put(&sheet, 3u * f, &fr->image);
            tool_sheet_put(&sheet, 3u * f + 1u, &pred.image);
            tool_sheet_put_error(&sheet, 3u * f + 2u, &pred.image, &fr->image, (float)error_scale);
        }
        if (split_res && eval_split_compute(&split, &pred.image, &fr->image, &fr->camera, (float)coverage_min,
                                            fr->file_path, &split_scratch.arena, &split_res[f]))
            goto out;
        if (res[f].object.nonfinite)
            fprintf(stderr, PROG ": note: frame %u (%s): %zu NaN/Inf predicted samples compared as 0\n", f,
                    tool_esc(fr->file_path), res[f].object.nonfinite);
        ltc_arena_rewind(&data.arena, mk);
    }
    memset(&mean, 0, sizeof mean);
#define MEAN(field) mean.field = mean_of(res, ref.dataset.frame_count, offsetof(frame_result, field))
    MEAN(object.psnr);
    MEAN(object.psnr_srgb);
    MEAN(object.ssim);
    MEAN(object.psnr_scaled);
    MEAN(full.psnr);
    MEAN(full.psnr_srgb);
    MEAN(full.ssim);
    MEAN(full.psnr_scaled);
#undef MEAN
    for (f = 0; f < ref.dataset.frame_count; f++)
        mean.object.pixels += res[f].object.pixels;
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
        for (f = 0; f < ref.dataset.frame_count; f++)
            print_json(ref.dataset.frames[f].file_path, &res[f], f + 1 == ref.dataset.frame_count);
        printf("  ],\n  \"mean\":\n");
        print_json("mean", &mean, 1);
        if (split_res)
            eval_split_print_json(&split, split_res, &ref.dataset);
        printf("}\n");
    } else {
        printf("%-24s %9s %9s %7s %9s | %9s %7s %9s  %s\n", "frame", "psnr", "psnr_srgb", "ssim", "psnr_scl",
               "full_psnr", "f_ssim", "f_psnr_sc", "object_pixels");
        for (f = 0; f < ref.dataset.frame_count; f++)
            print_text(ref.dataset.frames[f].file_path, &res[f]);
        print_text("mean", &mean);
        if (split_res)
            eval_split_print_text(&split, split_res, &ref.dataset);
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
    tool_arena_free(&data);
    tool_outputs_free(&outs);
    return rc;
}
