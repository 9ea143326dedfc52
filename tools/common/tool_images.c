/* tools/common/tool_images.c -- frames as EXR + PNG preview, contact sheets (tool_images.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/plugin_file.h"
#include "tool_args.h"
#include "tool_images.h"

static int write_image(const char *prog, const ltc_registry *reg, const char *plugin, const ltc_image *img,
                       const char *path)
{
    ltc_asset a;
    ltc_write_options wo;
    ltc_error err;
    memset(&a, 0, sizeof a);
    memset(&wo, 0, sizeof wo);
    ltc_error_clear(&err);
    a.kind = LTC_ASSET_IMAGE;
    a.image = *img;
    wo.version = LTC_PLUGIN_ABI_VERSION;
    wo.pixel_type = LTC_PIXEL_FLOAT;
    if (ltc_write_file(reg, plugin, &a, &wo, path, &err) != LTC_OK) {
        /* the file layer's messages name the file already */
        if (strstr(err.message, path))
            fprintf(stderr, "%s: %s\n", prog, err.message);
        else
            fprintf(stderr, "%s: %s: %s\n", prog, path, err.message);
        return 1;
    }
    return 0;
}

int tool_write_frame(const char *prog, const ltc_registry *reg, const char *dir, const char *name,
                     const ltc_image *rgba)
{
    char base[4096], path[4200];
    size_t n;
    ltc_image preview;
    int rc;
    while (name[0] == '.' && name[1] == '/')
        name += 2;
    if (snprintf(base, sizeof base, "%s/%s", dir, name) >= (int)sizeof base) {
        fprintf(stderr, "%s: %s/%s: path too long\n", prog, dir, name);
        return 1;
    }
    n = strlen(base);
    if (n > 4 && (!strcmp(base + n - 4, ".exr") || !strcmp(base + n - 4, ".png")))
        base[n - 4] = '\0';
    snprintf(path, sizeof path, "%s.exr", base);
    if (tool_out_file(prog, path) || write_image(prog, reg, "exr", rgba, path))
        return 1;
    preview = *rgba;
    preview.data = (float *)malloc((size_t)rgba->width * rgba->height * 4u * sizeof(float));
    if (!preview.data) {
        fprintf(stderr, "%s: no memory for a preview\n", prog);
        return 1;
    }
    preview.channels = 4;
    ltc_image_preview(rgba, 1.0f, &preview, NULL);
    snprintf(path, sizeof path, "%s.png", base);
    rc = write_image(prog, reg, "png", &preview, path);
    free(preview.data);
    return rc;
}

int tool_sheet_init(tool_sheet *s, size_t count, uint32_t width, uint32_t height)
{
    return tool_sheet_init_grid(s, count ? (uint32_t)ceil(sqrt((double)count)) : 0u, count, width, height);
}

int tool_sheet_init_grid(tool_sheet *s, uint32_t cols, size_t count, uint32_t width, uint32_t height)
{
    memset(s, 0, sizeof *s);
    if (count == 0 || cols == 0 || width == 0 || height == 0)
        return 1;
    s->cols = cols;
    s->rows = (uint32_t)((count + s->cols - 1) / s->cols);
    s->cell_w = width, s->cell_h = height;
    s->image.width = s->cols * width;
    s->image.height = s->rows * height;
    s->image.channels = 3;
    s->image.encoding = LTC_IMAGE_SRGB;
    s->image.data = (float *)calloc((size_t)s->image.width * s->image.height * 3u, sizeof(float));
    return s->image.data ? 0 : 1;
}

void tool_sheet_put(tool_sheet *s, size_t i, const ltc_image *rgba)
{
    ltc_image cell = *rgba;
    if (!s->image.data || i >= (size_t)s->cols * s->rows)
        return;
    cell.channels = 3;
    cell.data = (float *)malloc((size_t)rgba->width * rgba->height * 3u * sizeof(float));
    if (!cell.data)
        return;
    if (ltc_image_preview(rgba, 1.0f, &cell, NULL) == LTC_OK)
        ltc_image_blit(&s->image, &cell, (uint32_t)(i % s->cols) * s->cell_w, (uint32_t)(i / s->cols) * s->cell_h,
                       NULL);
    free(cell.data);
}

void tool_sheet_put_error(tool_sheet *s, size_t i, const ltc_image *a, const ltc_image *b, float full_scale)
{
    ltc_image cell = *a;
    size_t p, n = (size_t)a->width * a->height;
    if (!s->image.data || i >= (size_t)s->cols * s->rows || a->width != b->width || a->height != b->height ||
        a->channels < 3 || b->channels < 3 || !(full_scale > 0.0f))
        return;
    cell.channels = 3;
    cell.encoding = LTC_IMAGE_SRGB;
    cell.data = (float *)malloc(n * 3u * sizeof(float));
    if (!cell.data)
        return;
    for (p = 0; p < n; p++) {
        float e = 0.0f;
        int k;
        for (k = 0; k < 3; k++) {
            float d = a->data[p * a->channels + (size_t)k] - b->data[p * b->channels + (size_t)k];
            e += d == d ? fabsf(d) : full_scale * 3.0f;
        }
        e = e / (3.0f * full_scale);
        e = e < 0.0f ? 0.0f : e > 1.0f ? 1.0f : e;
        cell.data[3 * p + 0] = e * 3.0f > 1.0f ? 1.0f : e * 3.0f;
        cell.data[3 * p + 1] = e * 3.0f - 1.0f < 0.0f ? 0.0f : e * 3.0f - 1.0f > 1.0f ? 1.0f : e * 3.0f - 1.0f;
        cell.data[3 * p + 2] = e * 3.0f - 2.0f < 0.0f ? 0.0f : e * 3.0f - 2.0f;
    }
    ltc_image_blit(&s->image, &cell, (uint32_t)(i % s->cols) * s->cell_w, (uint32_t)(i / s->cols) * s->cell_h, NULL);
    free(cell.data);
}

int tool_sheet_write(const char *prog, const ltc_registry *reg, const tool_sheet *s, const char *path)
{
    return tool_out_file(prog, path) || write_image(prog, reg, "png", &s->image, path);
}

void tool_sheet_free(tool_sheet *s)
{
    free(s->image.data);
    memset(s, 0, sizeof *s);
}
