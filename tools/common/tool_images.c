/* tools/common/tool_images.c -- frames as EXR + PNG preview, contact sheets (tool_images.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/plugin_file.h"
#include "tool.h"
#include "tool_args.h"
#include "tool_images.h"

#define PATH_BYTES 4096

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
    if (tool_out_file(prog, path)) /* its folders */
        return 1;
    if (ltc_write_file(reg, plugin, &a, &wo, path, &err) != LTC_OK) {
        /* the file layer's messages name the file already */
        if (strstr(err.message, path))
            fprintf(stderr, "%s: %s\n", prog, tool_esc(err.message));
        else
            fprintf(stderr, "%s: %s: %s\n", prog, tool_esc(path), tool_esc(err.message));
        return 1;
    }
    return 0;
}

/* a frame's file_path without a leading "./" and a trailing .exr / .png, then ext; 0 when too long */
static int frame_name(const char *name, const char *ext, char *out, size_t size)
{
    size_t n;
    while (name[0] == '.' && name[1] == '/')
        name += 2;
    n = strlen(name);
    if (n > 4 && (!strcmp(name + n - 4, ".exr") || !strcmp(name + n - 4, ".png")))
        n -= 4;
    return snprintf(out, size, "%.*s%s", (int)n, name, ext) < (int)size;
}

int tool_claim_frame(tool_outputs *o, const char *name, const char *what)
{
    char exr[PATH_BYTES], png[PATH_BYTES];
    if (!frame_name(name, ".exr", exr, sizeof exr) || !frame_name(name, ".png", png, sizeof png)) {
        fprintf(stderr, "%s: %s: output name too long\n", o->prog, tool_esc(what ? what : name));
        return 1;
    }
    return tool_outputs_claim(o, exr, what) || tool_outputs_claim(o, png, what);
}

int tool_write_frame(tool_outputs *o, const ltc_registry *reg, const char *name, const char *what,
                     const ltc_image *rgba)
{
    char rel[PATH_BYTES], path[PATH_BYTES];
    ltc_image preview;
    int rc;
    if (!frame_name(name, ".exr", rel, sizeof rel)) {
        fprintf(stderr, "%s: %s: output name too long\n", o->prog, tool_esc(what ? what : name));
        return 1;
    }
    if (tool_outputs_path(o, rel, what, path, sizeof path) || write_image(o->prog, reg, "exr", rgba, path))
        return 1;
    frame_name(name, ".png", rel, sizeof rel);
    if (tool_outputs_path(o, rel, what, path, sizeof path))
        return 1;
    preview = *rgba;
    preview.data = (float *)malloc((size_t)rgba->width * rgba->height * 4u * sizeof(float));
    if (!preview.data) {
        fprintf(stderr, "%s: no memory for a preview\n", o->prog);
        return 1;
    }
    preview.channels = 4;
    ltc_image_preview(rgba, 1.0f, &preview, NULL);
    rc = write_image(o->prog, reg, "png", &preview, path);
    free(preview.data);
    return rc;
}

/* ---- contact sheets ---- */

int tool_sheet_init(tool_sheet *s, size_t count, uint32_t width, uint32_t height)
{
    return tool_sheet_init_grid(s, count ? (uint32_t)ceil(sqrt((double)count)) : 0u, count, width, height);
}

int tool_sheet_init_grid(tool_sheet *s, uint32_t cols, size_t count, uint32_t width, uint32_t height)
{
    uint32_t side;
    memset(s, 0, sizeof *s);
    if (count == 0 || cols == 0 || width == 0 || height == 0)
        return 1;
    side = width < height ? width : height;
    s->scale = (TOOL_SHEET_MIN_CELL + side - 1u) / side;
    s->cols = cols;
    s->rows = (uint32_t)((count + s->cols - 1) / s->cols);
    /* the enlargement never takes the sheet past TOOL_SHEET_MAX_PIXELS (one larger at 1 x stays at 1 x) */
    while (s->scale > 1u && (double)width * height * s->scale * s->scale * s->cols * s->rows > TOOL_SHEET_MAX_PIXELS)
        s->scale--;
    if ((uint64_t)width * s->scale * s->cols > 65536u || (uint64_t)height * s->scale * s->rows > 65536u)
        return 1; /* beyond what a sheet is for (and PNG encoders take) */
    s->cell_w = width * s->scale;
    s->cell_h = height * s->scale;
    s->image.width = s->cols * s->cell_w;
    s->image.height = s->rows * s->cell_h;
    s->image.channels = 3;
    s->image.encoding = LTC_IMAGE_SRGB;
    s->image.data = (float *)calloc((size_t)s->image.width * s->image.height * 3u, sizeof(float));
    return s->image.data ? 0 : 1;
}

/* cell (3-channel, cell_w / scale x cell_h / scale) into cell i of the sheet, each pixel scale x scale */
static void put_cell(tool_sheet *s, size_t i, const ltc_image *cell)
{
    uint32_t x0 = (uint32_t)(i % s->cols) * s->cell_w, y0 = (uint32_t)(i / s->cols) * s->cell_h, y, x;
    if (cell->width * s->scale != s->cell_w || cell->height * s->scale != s->cell_h)
        return;
    for (y = 0; y < s->cell_h; y++) {
        const float *src = cell->data + (size_t)(y / s->scale) * cell->width * 3u;
        float *dst = s->image.data + ((size_t)(y0 + y) * s->image.width + x0) * 3u;
        for (x = 0; x < s->cell_w; x++)
            memcpy(dst + 3u * x, src + 3u * (x / s->scale), 3u * sizeof(float));
    }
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
        put_cell(s, i, &cell);
    free(cell.data);
}

/* the heat map's colour of e in [0, 1]: black -> red -> yellow -> white (sRGB code values) */
static void heat(float e, float *rgb)
{
    int k;
    for (k = 0; k < 3; k++) {
        float v = e * 3.0f - (float)k;
        rgb[k] = v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
    }
}

void tool_sheet_put_error(tool_sheet *s, size_t i, const ltc_image *a, const ltc_image *b, float full_scale)
{
    ltc_image cell = *a;
    size_t p, n = (size_t)a->width * a->height;
    if (!s->image.data || i >= (size_t)s->cols * s->rows || a->width != b->width || a->height != b->height ||
        a->channels < 3 || b->channels < 3 || !(full_scale > 0.0f))
        return;
    s->error_scale = full_scale;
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
        heat(e < 0.0f ? 0.0f : e > 1.0f ? 1.0f : e, cell.data + 3 * p);
    }
    put_cell(s, i, &cell);
    free(cell.data);
}

/* ---- the scale's numbers: a 5 x 7 font of the characters %g prints ---- */

static const char font_chars[] = "0123456789.-+e";
static const unsigned char font_rows[sizeof font_chars - 1][7] = { /* 5 bits a row, the leftmost pixel 0x10 */
    {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}, /* 0 */
    {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}, /* 1 */
    {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}, /* 2 */
    {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}, /* 3 */
    {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}, /* 4 */
    {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}, /* 5 */
    {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}, /* 6 */
    {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}, /* 7 */
    {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}, /* 8 */
    {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}, /* 9 */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c}, /* . */
    {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}, /* - */
    {0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00}, /* + */
    {0x00, 0x00, 0x0e, 0x11, 0x1f, 0x10, 0x0e}, /* e */
};

static void set_pixel(ltc_image *img, int64_t x, int64_t y, const float rgb[3])
{
    if (x >= 0 && y >= 0 && x < (int64_t)img->width && y < (int64_t)img->height)
        memcpy(img->data + ((size_t)y * img->width + (size_t)x) * img->channels, rgb, 3u * sizeof(float));
}

uint32_t tool_draw_text(ltc_image *img, int32_t x, int32_t y, const char *text, uint32_t size, const float rgb[3])
{
    uint32_t n = 0;
    for (; *text; text++, n++) {
        const char *c = strchr(font_chars, *text);
        int r, b;
        uint32_t dy, dx;
        if (!c || !*c)
            continue;
        for (r = 0; r < 7; r++)
            for (b = 0; b < 5; b++)
                if (font_rows[c - font_chars][r] & (0x10 >> b))
                    for (dy = 0; dy < size; dy++)
                        for (dx = 0; dx < size; dx++)
                            set_pixel(img, (int64_t)x + (int64_t)(6u * size) * n + (int64_t)b * size + dx,
                                      (int64_t)y + (int64_t)r * size + dy, rgb);
    }
    return n ? (6u * n - 1u) * size : 0u;
}

/* the sheet with its scale below: a colour bar from 0 to the full scale, ticks and numbers at 0, half, full */
static int with_legend(const tool_sheet *s, ltc_image *out)
{
    static const float white[3] = {1.0f, 1.0f, 1.0f}, grey[3] = {0.12f, 0.12f, 0.12f};
    const uint32_t text = 2u, bar_y = 4u, bar_h = 12u, label_y = bar_y + bar_h + 5u, margin = 16u;
    uint32_t w = s->image.width, bar_w, x, y, k;
    size_t p;
    *out = s->image;
    out->height = s->image.height + TOOL_SHEET_LEGEND_HEIGHT;
    out->data = (float *)malloc((size_t)w * out->height * 3u * sizeof(float));
    if (!out->data)
        return 1;
    memcpy(out->data, s->image.data, (size_t)w * s->image.height * 3u * sizeof(float));
    for (p = (size_t)w * s->image.height; p < (size_t)w * out->height; p++)
        memcpy(out->data + 3u * p, grey, sizeof grey);
    bar_w = w > 2u * margin + 512u ? 512u : w > 2u * margin + 16u ? w - 2u * margin : w;
    for (x = 0; x < bar_w; x++) {
        float rgb[3];
        heat(bar_w > 1u ? (float)x / (float)(bar_w - 1u) : 1.0f, rgb);
        for (y = 0; y < bar_h; y++)
            set_pixel(out, (int64_t)(w > bar_w ? margin : 0u) + x, (int64_t)s->image.height + bar_y + y, rgb);
    }
    for (k = 0; k < 3; k++) { /* the ticks and their numbers, centred under them, kept inside the image */
        char label[32];
        int64_t tx = (int64_t)(w > bar_w ? margin : 0u) + (int64_t)((bar_w - 1u) * k / 2u), lx;
        uint32_t lw;
        snprintf(label, sizeof label, "%g", (double)s->error_scale * 0.5 * k);
        for (y = 0; y < 4u; y++)
            set_pixel(out, tx, (int64_t)s->image.height + bar_y + bar_h + y, white);
        lw = (6u * (uint32_t)strlen(label) - 1u) * text;
        lx = tx - (int64_t)lw / 2;
        if (lx < 0)
            lx = 0;
        if (lx + lw > w)
            lx = (int64_t)w - lw;
        tool_draw_text(out, (int32_t)lx, (int32_t)(s->image.height + label_y), label, text, white);
    }
    return 0;
}

int tool_sheet_write(tool_outputs *o, const ltc_registry *reg, const tool_sheet *s, const char *name)
{
    char path[PATH_BYTES];
    ltc_image img;
    int rc;
    if (tool_outputs_path(o, name, NULL, path, sizeof path))
        return 1;
    if (!(s->error_scale > 0.0f))
        return write_image(o->prog, reg, "png", &s->image, path);
    if (with_legend(s, &img)) {
        fprintf(stderr, "%s: no memory for the sheet %s\n", o->prog, tool_esc(path));
        return 1;
    }
    rc = write_image(o->prog, reg, "png", &img, path);
    free(img.data);
    return rc;
}

void tool_sheet_free(tool_sheet *s)
{
    free(s->image.data);
    memset(s, 0, sizeof *s);
}
