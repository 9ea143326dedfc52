/* core/invert_views.c -- the views as the inversion reads them: from a source, one at a time; which of their
 * pixels the data term uses (finite, in range, not clipped, where the mask agrees with the mesh); the sample a
 * memory bound asks for (stratified over texels or vertices and views, over direction cells and views for the
 * background); the visibility table's lossless packing. */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/invert.h"
#include "ltcir/texture.h"

/* ---- sources ------------------------------------------------------------------------------------------ */

static ltc_status array_read(void *user, uint32_t index, ltc_invert_view_data *out, ltc_error *err)
{
    const ltc_invert_view *v = (const ltc_invert_view *)user + index;
    (void)err;
    out->camera = v->camera;
    out->image = v->image;
    return LTC_OK;
}

void ltc__invert_array_source(const ltc_invert_view *views, uint32_t view_count, ltc_invert_view_source *out)
{
    memset(out, 0, sizeof *out);
    out->version = LTC_INVERT_VIEW_SOURCE_VERSION;
    out->view_count = views ? view_count : 0u;
    out->user = (void *)(uintptr_t)views; /* read-only through array_read */
    out->read = array_read;
}

ltc_status ltc__invert_check_source(const ltc_invert_view_source *src, ltc_error *err)
{
    if (!src || src->view_count == 0 || !src->read)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: no views");
    if (src->version != LTC_INVERT_VIEW_SOURCE_VERSION)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view source version %u (this library reads %u)",
                             (unsigned)src->version, (unsigned)LTC_INVERT_VIEW_SOURCE_VERSION);
    return LTC_OK;
}

ltc_status ltc__invert_read_view(const ltc_invert_view_source *src, uint32_t i, uint32_t w, uint32_t h,
                                 ltc_invert_view_data *v, ltc_error *err)
{
    ltc_status st;
    memset(v, 0, sizeof *v);
    ltc_error_clear(err);
    if ((st = src->read(src->user, i, v, err)) != LTC_OK)
        return ltc__invert_prefix_error(err, st, "view", (unsigned)i, ltc_status_str(st));
    if (!v->camera || !v->image || !v->image->data || v->image->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u: NULL camera or image, or fewer than 3 channels",
                             (unsigned)i);
    if ((st = ltc_camera_validate(v->camera, err)) != LTC_OK)
        return ltc__invert_prefix_error(err, st, "camera of view", (unsigned)i, "invalid");
    if (v->image->width != v->camera->width || v->image->height != v->camera->height)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u: image %ux%u, camera %ux%u", (unsigned)i,
                             (unsigned)v->image->width, (unsigned)v->image->height, (unsigned)v->camera->width,
                             (unsigned)v->camera->height);
    if (w && (v->camera->width != w || v->camera->height != h))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u is %ux%u, view 0 %ux%u", (unsigned)i,
                             (unsigned)v->camera->width, (unsigned)v->camera->height, (unsigned)w, (unsigned)h);
    if (v->mask && (!v->mask->data || v->mask->channels < 1 || v->mask->width != v->camera->width ||
                    v->mask->height != v->camera->height))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u: its mask is %ux%u with %u channels, the "
                             "image %ux%u", (unsigned)i, (unsigned)v->mask->width, (unsigned)v->mask->height,
                             (unsigned)v->mask->channels, (unsigned)v->camera->width, (unsigned)v->camera->height);
    if (!(v->exposure >= 0.0f) || v->exposure - v->exposure != 0.0f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u: exposure %g (0: unknown, else positive)",
                             (unsigned)i, (double)v->exposure);
    return LTC_OK;
}

void ltc__invert_release_view(const ltc_invert_view_source *src, uint32_t i)
{
    if (src->release)
        src->release(src->user, i);
}

/* ---- the pixels the data term uses -------------------------------------------------------------------- */

int ltc__invert_pixel_use(const ltc_invert_view_data *v, size_t px, float coverage, float limit, ltc__invert_leftout *lo)
{
    const float *y = v->image->data + px * v->image->channels;
    ltc__invert_leftout none;
    if (!lo)
        lo = &none;
    if (!ltc__invert_pixel_ok(y, limit)) {
        lo->masked++;
        lo->out_of_range += (uint64_t)ltc__invert_finite_rgb(y);
        return 0;
    }
    if (v->clip && v->clip[px]) {
        lo->masked++;
        if (v->clip[px] & LTC_CLIP_SATURATED)
            lo->saturated++;
        else
            lo->black++;
        return 0;
    }
    if (v->mask) {
        int object = v->mask->data[px * v->mask->channels] >= 0.5f, covered = coverage >= 0.5f;
        if (object != covered) {
            lo->masked++;
            if (object)
                lo->object_only++;
            else
                lo->mesh_only++;
            return 0;
        }
    }
    return 1;
}

/* ---- the sample --------------------------------------------------------------------------------------- */

uint32_t ltc__invert_point_cell(const ltc_invert_plan *plan, const ltc_invert_config *cfg, const ltc_mesh *mesh,
                                const ltc_gbuffer *gb, uint32_t p)
{
    uint32_t texel[4];
    float w[4];
    int k, best = 0;
    if (plan->domain == LTC_INVERT_DOMAIN_TEXTURE) {
        ltc_texture_footprint(cfg->tex_res, cfg->tex_res, LTC_INVERT_WRAP_S, LTC_INVERT_WRAP_T, gb->uv[0][p], gb->uv[1][p],
                              texel, w);
    } else {
        for (k = 0; k < 3; k++)
            texel[k] = mesh->indices[3u * (size_t)gb->triangle[p] + (unsigned)k];
        w[0] = 1.0f - gb->barycentric[0][p] - gb->barycentric[1][p];
        w[1] = gb->barycentric[0][p];
        w[2] = gb->barycentric[1][p];
        w[3] = -1.0f;
    }
    for (k = 1; k < 4; k++)
        if (w[k] > w[best])
            best = k;
    return texel[best] < plan->texel_count ? texel[best] : 0u;
}

uint32_t ltc__invert_direction_cell(const float d[3])
{
    const uint32_t W = LTC__INVERT_BG_CELLS_W, H = LTC__INVERT_BG_CELLS_W / 2u;
    float u, v;
    uint32_t col, row;
    ltc_equirect_uv(d, &u, &v);
    col = u > 0.0f ? (uint32_t)(u * (float)W) : 0u;
    row = v < 1.0f ? (uint32_t)((1.0f - v) * (float)H) : 0u;
    if (col >= W)
        col = W - 1u;
    if (row >= H)
        row = H - 1u;
    return row * W + col;
}

uint32_t ltc__invert_sample_key(uint64_t seed, uint32_t view, uint32_t pixel, uint32_t count)
{
    uint64_t s = (seed * 0x9E3779B97F4A7C15ull) ^ (((uint64_t)view << 32) | pixel), u, key;
    u = ltc__splitmix64(&s) >> 48; /* 16 bits, uniform */
    key = (u * (uint64_t)count) >> 8; /* uniform over [0, count) in 1/256ths: below b keeps about b / 256 of the cell */
    return key >= LTC__INVERT_KEYS ? LTC__INVERT_KEYS : (uint32_t)key;
}

void ltc__invert_count_cells(const ltc_invert_plan *plan, const ltc_invert_config *cfg, const ltc_mesh *mesh,
                             const ltc_camera *cam, const ltc_invert_view_data *view, const ltc_gbuffer *gb,
                             const uint8_t *flag, uint32_t *cells_pt, uint32_t *cells_bg)
{
    const uint32_t w = gb->width, n = gb->width * gb->height;
    uint32_t p;
    memset(cells_pt, 0, (size_t)plan->texel_count * sizeof(uint32_t));
    memset(cells_bg, 0, (size_t)LTC__INVERT_BG_CELLS * sizeof(uint32_t));
    for (p = 0; p < gb->point_count; p++) {
        uint32_t px = gb->pixel[p];
        float cov = gb->coverage[px];
        if (cov > 0.0f && ltc__invert_pixel_use(view, px, cov, plan->out_of_range, NULL))
            cells_pt[ltc__invert_point_cell(plan, cfg, mesh, gb, p)]++;
    }
    for (p = 0; p < n; p++) {
        float o[3], d[3];
        if (flag[p] || !ltc__invert_pixel_use(view, p, 0.0f, plan->out_of_range, NULL))
            continue;
        ltc_camera_ray(cam, (float)(p % w) + 0.5f, (float)(p / w) + 0.5f, o, d);
        cells_bg[ltc__invert_direction_cell(d)]++;
    }
}

/* ---- the visibility's packing ------------------------------------------------------------------------- */

/* the fractions ltc_visibility_compute gives with `rays` rays: round(255 open / up), 1 <= up <= rays (its integer
 * formula), in code order (ascending) */
void ltc__invert_visibility_codes(unsigned rays, uint8_t code[256], uint8_t value[256])
{
    uint8_t seen[256];
    unsigned up, open, v, n = 0;
    memset(seen, 0, sizeof seen);
    for (up = 1; up <= rays; up++)
        for (open = 0; open <= up; open++)
            seen[(255u * open + up / 2u) / up] = 1;
    memset(code, 0xff, 256);
    memset(value, 0, 256);
    for (v = 0; v < 256; v++)
        if (seen[v]) {
            code[v] = (uint8_t)n;
            value[n++] = (uint8_t)v;
        }
}

uint32_t ltc__invert_visibility_bits(unsigned shadows, unsigned rays)
{
    uint8_t code[256], value[256];
    unsigned n = 0, v;
    if (!shadows)
        return 0u;
    ltc__invert_visibility_codes(rays < 1u ? 1u : rays > 64u ? 64u : rays, code, value);
    for (v = 0; v < 256; v++)
        n += code[v] != 0xff;
    return n <= 2u ? 1u : n <= 4u ? 2u : n <= 16u ? 4u : 8u;
}

size_t ltc__invert_visibility_row(uint32_t triangles, uint32_t bits)
{
    return ((size_t)triangles * bits + 7u) / 8u;
}

ltc_status ltc__invert_pack_visibility(ltc_invert *inv, size_t first, const uint8_t *fraction, size_t n)
{
    const uint32_t T = inv->plan.light_triangles, bits = inv->plan.visibility_bits;
    size_t i, t;
    for (i = 0; i < n; i++) {
        uint8_t *row = inv->visibility + (first + i) * inv->vis_row;
        const uint8_t *f = fraction + i * T;
        if (bits == 8u) {
            memcpy(row, f, T);
            continue;
        }
        memset(row, 0, inv->vis_row);
        for (t = 0; t < T; t++) {
            uint8_t c = inv->vis_code[f[t]];
            if (c == 0xff)
                return LTC_ERR_INVALID_ARG; /* a fraction the rays cannot give: internal */
            row[(t * bits) >> 3] |= (uint8_t)(c << ((t * bits) & 7u));
        }
    }
    return LTC_OK;
}

const uint8_t *ltc__invert_point_vis(const ltc_invert *inv, size_t p, uint8_t *buf)
{
    const uint32_t T = inv->plan.light_triangles, bits = inv->plan.visibility_bits, mask = (1u << bits) - 1u;
    const uint8_t *row;
    size_t t;
    if (!inv->visibility)
        return NULL;
    row = inv->visibility + p * inv->vis_row;
    if (bits == 8u)
        return row;
    for (t = 0; t < T; t++)
        buf[t] = inv->vis_value[(row[(t * bits) >> 3] >> ((t * bits) & 7u)) & mask];
    return buf;
}
