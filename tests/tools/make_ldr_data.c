/* tests/tools/make_ldr_data.c -- LDR photographs of an HDR dataset, as a camera that does not report its exposure
 * takes them: each frame's linear radiance times a per-view exposure e = 2^(stops x (2u - 1)) (u uniform in [0, 1)
 * from the seed and the view), clamped to [0, 1], sRGB-encoded and written as a baseline JPEG (quality 90 unless
 * given; no EXIF, so the exposure is unknown to a reader), with the frame's coverage as a mask if asked. The
 * cameras are the dataset's.
 *
 *     make_ldr_data IN_DATASET OUT_DIR [--stops S] [--seed N] [--quality Q] [--masks]
 *
 * IN_DATASET is a transforms JSON (or a COLMAP model) of EXR frames, read one at a time. Writes OUT_DIR/images/r_NNN.jpg,
 * with --masks OUT_DIR/masks/r_NNN.png (255 where the coverage is at least 0.5), OUT_DIR/transforms.json (camera_angle_x,
 * w, h, and each frame's file_path, mask_path and transform_matrix) and OUT_DIR/exposures.json (the exposure of every
 * frame, in order). scripts/make_ldr_capture.sh runs it on the Blender datasets; tests/tools/capture_check.sh (case
 * ldr) on the test split in tests/data. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ltcir/plugin_all.h"
#include "ltcir/plugin_dataset.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_png.h"

static int write_file(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(p, 1, n, f) != n) {
        fprintf(stderr, "make_ldr_data: cannot write %s\n", path);
        if (f)
            fclose(f);
        return 1;
    }
    return fclose(f) != 0;
}

/* u in [0, 1) of view v (splitmix64 of the seed and the view) */
static double uniform_of(unsigned long seed, unsigned v)
{
    unsigned long long z = (unsigned long long)seed * 0x9E3779B97F4A7C15ull + (unsigned long long)v + 1u;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

int main(int argc, char **argv)
{
    double stops = 0.0;
    unsigned long seed = 1;
    int quality = 90, masks = 0, i, rc = 1;
    ltc_registry reg;
    ltc_error err;
    ltc_dataset ds;
    ltc_dataset_options dopt;
    ltc_load_options lo;
    ltc_arena arena, fa;
    void *block = NULL, *fblock = NULL;
    size_t fbytes;
    char path[8192];
    FILE *js = NULL, *ex = NULL;
    uint32_t f;
    if (argc < 3) {
        fprintf(stderr, "usage: make_ldr_data IN_DATASET OUT_DIR [--stops S] [--seed N] [--quality Q] [--masks]\n");
        return 2;
    }
    for (i = 3; i < argc; i++) {
        if (!strcmp(argv[i], "--stops") && i + 1 < argc)
            stops = atof(argv[++i]);
        else if (!strcmp(argv[i], "--seed") && i + 1 < argc)
            seed = strtoul(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--quality") && i + 1 < argc)
            quality = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--masks"))
            masks = 1;
        else {
            fprintf(stderr, "make_ldr_data: unknown argument %s\n", argv[i]);
            return 2;
        }
    }
    ltc_error_clear(&err);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK)
        return fprintf(stderr, "make_ldr_data: %s\n", err.message), 1;
    block = malloc((size_t)64 << 20);
    if (!block)
        return 1;
    ltc_arena_init(&arena, block, (size_t)64 << 20);
    memset(&dopt, 0, sizeof dopt);
    memset(&lo, 0, sizeof lo);
    lo.registry = &reg;
    lo.flags = LTC_LOAD_SKIP_FRAMES | LTC_LOAD_RESOLVE_FRAMES;
    if (ltc_load_dataset_path(&reg, argv[1], &dopt, &lo, &arena, &ds, &err) != LTC_OK) {
        fprintf(stderr, "make_ldr_data: %s: %s\n", argv[1], err.message);
        goto out;
    }
    fbytes = (size_t)ds.frames[0].camera.width * ds.frames[0].camera.height * 64u + ((size_t)64 << 20);
    fblock = malloc(fbytes);
    if (!fblock)
        goto out;
    mkdir(argv[2], 0777);
    snprintf(path, sizeof path, "%s/images", argv[2]);
    mkdir(path, 0777);
    if (masks) {
        snprintf(path, sizeof path, "%s/masks", argv[2]);
        mkdir(path, 0777);
    }
    snprintf(path, sizeof path, "%s/transforms.json", argv[2]);
    js = fopen(path, "w");
    snprintf(path, sizeof path, "%s/exposures.json", argv[2]);
    ex = fopen(path, "w");
    if (!js || !ex) {
        fprintf(stderr, "make_ldr_data: cannot write into %s\n", argv[2]);
        goto out;
    }
    fprintf(js, "{\n \"camera_angle_x\": %.9g,\n \"w\": %u,\n \"h\": %u,\n \"frames\": [\n", (double)ds.camera_angle_x,
            ds.frames[0].camera.width, ds.frames[0].camera.height);
    fprintf(ex, "{\n \"stops\": %g,\n \"seed\": %lu,\n \"quality\": %d,\n \"exposure\": [", stops, seed, quality);
    for (f = 0; f < ds.frame_count; f++) {
        ltc_frame fr;
        ltc_image rgb, mask;
        void *bytes = NULL;
        size_t n, p, np;
        double e = exp2(stops * (2.0 * uniform_of(seed, f) - 1.0));
        int r, k;
        ltc_arena_init(&fa, fblock, fbytes);
        fr = ds.frames[f];
        if (ltc_dataset_load_frame(argv[1], &dopt, &lo, NULL, &fa, &fr, &err) != LTC_OK) {
            fprintf(stderr, "make_ldr_data: frame %u: %s\n", f, err.message);
            goto out;
        }
        np = (size_t)fr.image.width * fr.image.height;
        if (ltc_image_alloc(&rgb, &fa, fr.image.width, fr.image.height, 3, &err) != LTC_OK ||
            (masks && ltc_image_alloc(&mask, &fa, fr.image.width, fr.image.height, 1, &err) != LTC_OK)) {
            fprintf(stderr, "make_ldr_data: frame %u: %s\n", f, err.message);
            goto out;
        }
        for (p = 0; p < np; p++) {
            const float *px = fr.image.data + p * fr.image.channels;
            for (k = 0; k < 3; k++)
                rgb.data[3 * p + (size_t)k] = ltc_linear_to_srgb((float)(e * (double)px[k]));
            if (masks)
                mask.data[p] = fr.image.channels > 3 && px[3] >= 0.5f ? 1.0f : 0.0f;
        }
        if (ltc_jpeg_encode(&rgb, quality, &bytes, &n, &err) != LTC_OK) {
            fprintf(stderr, "make_ldr_data: frame %u: %s\n", f, err.message);
            goto out;
        }
        snprintf(path, sizeof path, "%s/images/r_%03u.jpg", argv[2], f);
        r = write_file(path, bytes, n);
        free(bytes);
        if (r)
            goto out;
        if (masks) {
            if (ltc_png_encode(&mask, &bytes, &n, &err) != LTC_OK) {
                fprintf(stderr, "make_ldr_data: frame %u mask: %s\n", f, err.message);
                goto out;
            }
            snprintf(path, sizeof path, "%s/masks/r_%03u.png", argv[2], f);
            r = write_file(path, bytes, n);
            free(bytes);
            if (r)
                goto out;
        }
        fprintf(js, "  {\"file_path\": \"images/r_%03u.jpg\", ", f);
        if (masks)
            fprintf(js, "\"mask_path\": \"masks/r_%03u.png\", ", f);
        fprintf(js, "\"transform_matrix\": [");
        for (r = 0; r < 4; r++)
            fprintf(js, "%s[%.9g, %.9g, %.9g, %.9g]", r ? ", " : "", (double)fr.camera.c2w[4 * r],
                    (double)fr.camera.c2w[4 * r + 1], (double)fr.camera.c2w[4 * r + 2], (double)fr.camera.c2w[4 * r + 3]);
        fprintf(js, "]}%s\n", f + 1 < ds.frame_count ? "," : "");
        fprintf(ex, "%s%.9g", f ? ", " : "", e);
    }
    fprintf(js, " ]\n}\n");
    fprintf(ex, "]\n}\n");
    rc = 0;
out:
    if (js && fclose(js))
        rc = 1;
    if (ex && fclose(ex))
        rc = 1;
    free(block);
    free(fblock);
    return rc;
}
