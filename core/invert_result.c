/* core/invert_result.c -- what the inversion recovered: textures or per-vertex material, a first estimate of
 * the light, a given starting material, the comparison with a known material. */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/invert.h"
#include "ltcir/texture.h"

/* the map texel of direction d */
static size_t map_texel(const ltc_image *map, const float d[3])
{
    float u, v;
    uint32_t col, row;
    ltc_equirect_uv(d, &u, &v);
    col = (uint32_t)(u * (float)map->width);
    row = (uint32_t)((1.0f - v) * (float)map->height);
    if (col >= map->width)
        col = map->width - 1u;
    if (row >= map->height)
        row = map->height - 1u;
    return (size_t)row * map->width + col;
}

/* rgb / (r + g + b), grey for black (or anything without a positive sum) */
static void chromaticity(const float *rgb, double c[3])
{
    double s = (double)rgb[0] + (double)rgb[1] + (double)rgb[2];
    int k;
    for (k = 0; k < 3; k++)
        c[k] = s > 0.0 ? (double)rgb[k] / s : 1.0 / 3.0;
}


ltc_status ltc_invert_textures(const ltc_invert *inv, ltc_image *base_color, ltc_image *metallic_roughness,
                               ltc_error *err)
{
    const uint32_t R = inv ? inv->cfg.tex_res : 0u;
    size_t i, X = (size_t)R * R;
    int k;
    if (!inv)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert textures: NULL");
    if (inv->plan.domain != LTC_INVERT_DOMAIN_TEXTURE)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert textures: the material is per vertex (ltc_invert_vertex_material)");
    if ((base_color && (base_color->width != R || base_color->height != R || base_color->channels < 3 || !base_color->data)) ||
        (metallic_roughness && (metallic_roughness->width != R || metallic_roughness->height != R ||
                                metallic_roughness->channels < 3 || !metallic_roughness->data)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert textures: images must be %ux%u with 3 or 4 channels",
                             (unsigned)R, (unsigned)R);
    for (i = 0; i < X; i++) {
        if (base_color) {
            float *px = base_color->data + i * base_color->channels;
            for (k = 0; k < 3; k++)
                px[k] = inv->texels[k][i];
            if (base_color->channels == 4)
                px[3] = 1.0f;
        }
        if (metallic_roughness) {
            float *px = metallic_roughness->data + i * metallic_roughness->channels;
            px[0] = 1.0f;
            px[1] = inv->texels[3][i];
            px[2] = inv->texels[4][i];
            if (metallic_roughness->channels == 4)
                px[3] = 1.0f;
        }
    }
    if (base_color)
        base_color->encoding = LTC_IMAGE_LINEAR;
    if (metallic_roughness)
        metallic_roughness->encoding = LTC_IMAGE_LINEAR;
    return LTC_OK;
}

/* ---- a first estimate of the light, and a given starting material ------------------------------------- */

ltc_status ltc_invert_observed_map(const ltc_invert *inv, const ltc_image *fallback, ltc_image *map,
                                   uint32_t *observed, ltc_error *err)
{
    size_t i, n, b;
    uint32_t seen = 0;
    ltc_status st;
    if (!inv || !map || !map->data || map->channels != 4)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert observed map: NULL, or the map is not RGBA");
    if ((st = ltc_equirect_check_shape(map, err)) != LTC_OK)
        return st;
    if (fallback && (fallback->width != map->width || fallback->height != map->height || fallback->channels < 3 ||
                     !fallback->data))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert observed map: the fallback must be %ux%u with RGB",
                             (unsigned)map->width, (unsigned)map->height);
    n = (size_t)map->width * map->height;
    memset(map->data, 0, n * 4u * sizeof(float));
    for (b = 0; b < inv->plan.background_count; b++) {
        float *px = map->data + map_texel(map, inv->bg_direction + 3u * b) * 4u;
        int c;
        for (c = 0; c < 3; c++)
            px[c] += inv->bg_target[3u * b + (size_t)c];
        px[3] += 1.0f;
    }
    for (i = 0; i < n; i++) {
        float *px = map->data + i * 4u;
        int c;
        if (px[3] > 0.0f) {
            for (c = 0; c < 3; c++)
                px[c] /= px[3];
            seen++;
        } else
            for (c = 0; c < 3; c++)
                px[c] = fallback ? fallback->data[i * fallback->channels + (size_t)c] : 0.0f;
        px[3] = 1.0f;
    }
    map->encoding = LTC_IMAGE_LINEAR;
    if (observed)
        *observed = seen;
    return LTC_OK;
}

ltc_status ltc_invert_compare_light(const ltc_invert *inv, const ltc_image *recovered, const ltc_image *truth,
                                    ltc_arena *scratch, ltc_invert_light_error *out, ltc_error *err)
{
    double w_sum[2] = {0.0, 0.0}, chroma[2] = {0.0, 0.0}, rec[2] = {0.0, 0.0}, tru[2] = {0.0, 0.0};
    ltc_arena_mark mark;
    uint8_t *seen;
    ltc_status st;
    size_t i, n, b;
    uint32_t row;
    if (!inv || !recovered || !truth || !scratch || !out || !recovered->data || !truth->data)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert compare light: NULL argument");
    memset(out, 0, sizeof *out);
    if ((st = ltc_equirect_check_shape(truth, err)) != LTC_OK)
        return ltc__invert_prefix_error(err, st, "compare light: the true map", ~0u, "not 2:1");
    if (recovered->width != truth->width || recovered->height != truth->height || recovered->channels < 3 ||
        truth->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert compare light: the recovered map is %ux%u, the true one %ux%u (both RGB, one size)",
                             (unsigned)recovered->width, (unsigned)recovered->height, (unsigned)truth->width,
                             (unsigned)truth->height);
    n = (size_t)truth->width * truth->height;
    mark = ltc_arena_save(scratch);
    if ((st = ltc_arena_alloc(scratch, n, 0, (void **)&seen)) != LTC_OK)
        return ltc_error_set(err, st, "invert compare light: %zu scratch bytes needed", n);
    memset(seen, 0, n);
    for (b = 0; b < inv->plan.background_count; b++)
        seen[map_texel(truth, inv->bg_direction + 3u * b)] = 1;
    for (row = 0, i = 0; row < truth->height; row++) {
        /* a texel's solid angle: its band's cosine of latitude at the centre (the same for every column) */
        double lat = 3.14159265358979323846 * (0.5 - ((double)row + 0.5) / (double)truth->height), w = cos(lat);
        uint32_t col;
        for (col = 0; col < truth->width; col++, i++) {
            const float *a = recovered->data + i * recovered->channels, *t = truth->data + i * truth->channels;
            double ca[3], ct[3], d2 = 0.0;
            int k, part = seen[i] ? 0 : 1;
            chromaticity(a, ca);
            chromaticity(t, ct);
            for (k = 0; k < 3; k++)
                d2 += (ca[k] - ct[k]) * (ca[k] - ct[k]);
            w_sum[part] += w;
            chroma[part] += w * sqrt(d2);
            rec[part] += w * ((double)a[0] + (double)a[1] + (double)a[2]) / 3.0;
            tru[part] += w * ((double)t[0] + (double)t[1] + (double)t[2]) / 3.0;
            if (part == 0)
                out->seen_texels++;
            else
                out->unseen_texels++;
        }
    }
    ltc_arena_rewind(scratch, mark);
    out->seen_fraction = w_sum[0] + w_sum[1] > 0.0 ? w_sum[0] / (w_sum[0] + w_sum[1]) : 0.0;
    out->chroma_seen = w_sum[0] > 0.0 ? chroma[0] / w_sum[0] : 0.0;
    out->chroma_unseen = w_sum[1] > 0.0 ? chroma[1] / w_sum[1] : 0.0;
    out->radiance_ratio_seen = tru[0] > 0.0 ? rec[0] / tru[0] : 0.0;
    out->radiance_ratio_unseen = tru[1] > 0.0 ? rec[1] / tru[1] : 0.0;
    return LTC_OK;
}

ltc_status ltc_invert_set_material(ltc_invert *inv, const ltc_image *base_color, const ltc_image *metallic_roughness,
                                   ltc_error *err)
{
    const uint32_t R = inv ? inv->cfg.tex_res : 0u;
    size_t i, X = (size_t)R * R;
    int k;
    if (!inv || !base_color || !metallic_roughness || !base_color->data || !metallic_roughness->data)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: NULL");
    if (inv->step != 0 || inv->light_steps != 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: only before the first step");
    if (inv->plan.domain != LTC_INVERT_DOMAIN_TEXTURE)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert set material: the material is per vertex (ltc_invert_set_vertex_material)");
    if (base_color->width != R || base_color->height != R || base_color->channels < 3 || metallic_roughness->width != R ||
        metallic_roughness->height != R || metallic_roughness->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: the images must be %ux%u with 3 or 4 channels",
                             (unsigned)R, (unsigned)R);
    for (i = 0; i < X; i++) {
        const float *b = base_color->data + i * base_color->channels, *mr = metallic_roughness->data + i * metallic_roughness->channels;
        for (k = 0; k < 3; k++)
            if (!(b[k] >= 0.0f && b[k] <= 1.0f))
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: base colour texel %zu outside [0, 1]", i);
        if (!(mr[1] >= 0.0f && mr[1] <= 1.0f) || !(mr[2] >= 0.0f && mr[2] <= 1.0f))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: metallic-roughness texel %zu outside [0, 1]", i);
    }
    for (i = 0; i < X; i++) {
        const float *b = base_color->data + i * base_color->channels, *mr = metallic_roughness->data + i * metallic_roughness->channels;
        for (k = 0; k < 3; k++)
            inv->texels[k][i] = b[k];
        inv->texels[3][i] = ltc__invert_clampf(mr[1], LTC_INVERT_ROUGHNESS_MIN, 1.0f);
        inv->texels[4][i] = mr[2];
        inv->rough0[i] = inv->texels[3][i];
    }
    inv->material_given = 1;
    return LTC_OK;
}

/* a mesh that can hold the vertex domain's material */
static ltc_status check_vertex_mesh(const ltc_invert *inv, const ltc_mesh *mesh, const char *what, ltc_error *err)
{
    if (!inv || !mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert %s: NULL", what);
    if (inv->plan.domain != LTC_INVERT_DOMAIN_VERTEX)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert %s: the material is textures (ltc_invert_textures)", what);
    if (mesh->vertex_count != inv->plan.texel_count || !mesh->colors || !mesh->roughness_metallic)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert %s: the mesh must have %u vertices and per-vertex material arrays "
                             "(ltc_mesh_add_vertex_material)",
                             what, (unsigned)inv->plan.texel_count);
    return LTC_OK;
}

ltc_status ltc_invert_vertex_material(const ltc_invert *inv, ltc_mesh *mesh, ltc_error *err)
{
    ltc_status st = check_vertex_mesh(inv, mesh, "vertex material", err);
    size_t i;
    int k;
    if (st != LTC_OK)
        return st;
    for (i = 0; i < inv->plan.texel_count; i++) {
        for (k = 0; k < 3; k++)
            mesh->colors[4u * i + (size_t)k] = inv->texels[k][i];
        mesh->colors[4u * i + 3u] = 1.0f;
        mesh->roughness_metallic[2u * i] = inv->texels[3][i];
        mesh->roughness_metallic[2u * i + 1u] = inv->texels[4][i];
    }
    for (i = 0; i < mesh->primitive_count; i++)
        mesh->primitives[i].has_colors = mesh->primitives[i].has_roughness_metallic = 1u;
    return LTC_OK;
}

ltc_status ltc_invert_set_vertex_material(ltc_invert *inv, const ltc_mesh *mesh, ltc_error *err)
{
    ltc_status st = check_vertex_mesh(inv, mesh, "set vertex material", err);
    size_t i;
    int k;
    if (st != LTC_OK)
        return st;
    if (inv->step != 0 || inv->light_steps != 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set vertex material: only before the first step");
    for (i = 0; i < inv->plan.texel_count; i++) {
        const float *c = mesh->colors + 4u * i, *rm = mesh->roughness_metallic + 2u * i;
        for (k = 0; k < 3; k++)
            if (!(c[k] >= 0.0f && c[k] <= 1.0f))
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set vertex material: vertex %zu's colour outside [0, 1]", i);
        if (!(rm[0] >= 0.0f && rm[0] <= 1.0f) || !(rm[1] >= 0.0f && rm[1] <= 1.0f))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                                 "invert set vertex material: vertex %zu's roughness or metallic outside [0, 1]", i);
    }
    for (i = 0; i < inv->plan.texel_count; i++) {
        for (k = 0; k < 3; k++)
            inv->texels[k][i] = mesh->colors[4u * i + (size_t)k];
        inv->texels[3][i] = ltc__invert_clampf(mesh->roughness_metallic[2u * i], LTC_INVERT_ROUGHNESS_MIN, 1.0f);
        inv->texels[4][i] = mesh->roughness_metallic[2u * i + 1u];
        inv->rough0[i] = inv->texels[3][i];
    }
    inv->material_given = 1;
    return LTC_OK;
}

/* ---- comparing with a known material ------------------------------------------------------------------ */

/* the ground truth's material (its first primitive's, or the default) and whether it fits the domain */
static ltc_status truth_material(const ltc_invert *inv, const ltc_mesh *truth, const ltc_material *def,
                                 const ltc_material **m, ltc_error *err)
{
    const size_t X = inv->plan.texel_count;
    if (inv->plan.domain == LTC_INVERT_DOMAIN_VERTEX && truth->vertex_count != X)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert compare: the material is per vertex and the ground truth has %u vertices, not %u",
                             (unsigned)truth->vertex_count, (unsigned)X);
    *m = truth->primitive_count && truth->primitives[0].material >= 0 &&
                 (uint32_t)truth->primitives[0].material < truth->material_count
             ? &truth->materials[truth->primitives[0].material]
             : def;
    return LTC_OK;
}

/* texel (vertex) i's errors against the truth: the largest base-colour channel's, roughness's, metallic's */
static void texel_errors(const ltc_invert *inv, const ltc_mesh *truth, const ltc_material *m, size_t i, float *eb,
                         float *er, float *em)
{
    const int vertex = inv->plan.domain == LTC_INVERT_DOMAIN_VERTEX;
    float base[3], uv[2], r, mt;
    int k;
    if (!vertex) {
        uv[0] = ((float)(i % inv->cfg.tex_res) + 0.5f) / (float)inv->cfg.tex_res;
        uv[1] = ((float)(i / inv->cfg.tex_res) + 0.5f) / (float)inv->cfg.tex_res;
    } else {
        uv[0] = truth->uvs ? truth->uvs[2u * i] : 0.0f;
        uv[1] = truth->uvs ? truth->uvs[2u * i + 1u] : 0.0f;
    }
    if (!vertex || truth->uvs)
        ltc_material_sample(truth, m, uv, base, &r, &mt);
    else {
        for (k = 0; k < 3; k++)
            base[k] = m->base_color[k];
        r = m->roughness;
        mt = m->metallic;
    }
    if (vertex && truth->colors)
        for (k = 0; k < 3; k++)
            base[k] *= truth->colors[4u * i + (size_t)k];
    if (vertex && truth->roughness_metallic) {
        r *= truth->roughness_metallic[2u * i];
        mt *= truth->roughness_metallic[2u * i + 1u];
    }
    *eb = 0.0f;
    for (k = 0; k < 3; k++) {
        float e = fabsf(inv->texels[k][i] - ltc__invert_clampf(base[k], 0.0f, 1.0f));
        *eb = e > *eb ? e : *eb;
    }
    *er = fabsf(inv->texels[3][i] - ltc__invert_clampf(r, 0.0f, 1.0f));
    *em = fabsf(inv->texels[4][i] - ltc__invert_clampf(mt, 0.0f, 1.0f));
}

ltc_status ltc_invert_compare_material(const ltc_invert *inv, const ltc_mesh *truth, ltc_invert_material_error *out,
                                       ltc_error *err)
{
    ltc_material def;
    const ltc_material *m = NULL;
    size_t i, X;
    double sb = 0.0, sr = 0.0, sm = 0.0;
    ltc_status st;
    if (!inv || !truth || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert compare: NULL");
    memset(out, 0, sizeof *out);
    X = inv->plan.texel_count;
    ltc_material_default(&def);
    if ((st = truth_material(inv, truth, &def, &m, err)) != LTC_OK)
        return st;
    for (i = 0; i < X; i++) {
        float eb, er, em;
        if (!(inv->texel_seen[i] >= LTC_INVERT_SEEN_WEIGHT))
            continue;
        texel_errors(inv, truth, m, i, &eb, &er, &em);
        out->texels++;
        out->base_color_within += eb <= LTC_INVERT_TOL_BASE_COLOR;
        out->roughness_within += er <= LTC_INVERT_TOL_ROUGHNESS;
        out->metallic_within += em <= LTC_INVERT_TOL_METALLIC;
        sb += (double)eb;
        sr += (double)er;
        sm += (double)em;
    }
    if (out->texels) {
        out->base_color_mean = sb / out->texels;
        out->roughness_mean = sr / out->texels;
        out->metallic_mean = sm / out->texels;
    }
    return LTC_OK;
}

/* a texel's base-colour confidence: its least certain channel's */
static float base_confidence(const float *const conf[LTC_INVERT_CHANNELS], size_t i)
{
    float c = conf[0][i];
    c = conf[1][i] < c ? conf[1][i] : c;
    return conf[2][i] < c ? conf[2][i] : c;
}

/* o[a] before o[b]: lower confidence first, ties by index (a total order, so the sort is deterministic) */
static int conf_before(const float *const conf[LTC_INVERT_CHANNELS], uint32_t a, uint32_t b)
{
    float ca = base_confidence(conf, a), cb = base_confidence(conf, b);
    return ca != cb ? ca < cb : a < b;
}

static void conf_sift(const float *const conf[LTC_INVERT_CHANNELS], uint32_t *o, size_t root, size_t n)
{
    for (;;) {
        size_t child = 2u * root + 1u;
        uint32_t t;
        if (child >= n)
            return;
        if (child + 1u < n && conf_before(conf, o[child], o[child + 1u]))
            child++;
        if (!conf_before(conf, o[root], o[child]))
            return;
        t = o[root], o[root] = o[child], o[child] = t;
        root = child;
    }
}

ltc_status ltc_invert_compare_confidence(const ltc_invert *inv, const ltc_mesh *truth,
                                         const float *const confidence[LTC_INVERT_CHANNELS], float low_fraction,
                                         ltc_arena *scratch, ltc_invert_confidence_error *out, ltc_error *err)
{
    ltc_material def;
    const ltc_material *m = NULL;
    ltc_arena_mark mark;
    uint32_t *order;
    float *eb;
    size_t i, n = 0, X, k, low;
    double s_low = 0.0, s_rest = 0.0;
    ltc_status st;
    int c;
    if (!inv || !truth || !confidence || !scratch || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert compare confidence: NULL argument");
    for (c = 0; c < LTC_INVERT_CHANNELS; c++)
        if (!confidence[c])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert compare confidence: channel %d is NULL", c);
    if (!(low_fraction >= 0.0f && low_fraction <= 1.0f))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert compare confidence: low_fraction outside [0, 1]");
    memset(out, 0, sizeof *out);
    X = inv->plan.texel_count;
    ltc_material_default(&def);
    if ((st = truth_material(inv, truth, &def, &m, err)) != LTC_OK)
        return st;
    mark = ltc_arena_save(scratch);
    if ((st = ltc_arena_alloc_array(scratch, X, sizeof(uint32_t), 0, (void **)&order)) != LTC_OK ||
        (st = ltc_arena_alloc_array(scratch, X, sizeof(float), 0, (void **)&eb)) != LTC_OK) {
        ltc_arena_rewind(scratch, mark);
        return ltc_error_set(err, st, "invert compare confidence: %zu scratch bytes needed", 8u * X);
    }
    for (i = 0; i < X; i++) {
        float er, em;
        if (!(inv->texel_seen[i] >= LTC_INVERT_SEEN_WEIGHT))
            continue;
        texel_errors(inv, truth, m, i, &eb[i], &er, &em);
        order[n++] = (uint32_t)i;
    }
    for (k = n / 2u; k-- > 0;)
        conf_sift(confidence, order, k, n);
    for (k = n; k-- > 1;) {
        uint32_t x = order[0];
        order[0] = order[k], order[k] = x;
        conf_sift(confidence, order, 0, k);
    }
    low = (size_t)floor((double)low_fraction * (double)n + 0.5);
    for (k = 0; k < n; k++) {
        if (k < low) {
            s_low += (double)eb[order[k]];
            out->low_confidence = (double)base_confidence(confidence, order[k]);
        } else
            s_rest += (double)eb[order[k]];
    }
    ltc_arena_rewind(scratch, mark);
    out->texels = (uint32_t)n;
    out->low_texels = (uint32_t)low;
    out->low_mean = low ? s_low / (double)low : 0.0;
    out->rest_mean = n > low ? s_rest / (double)(n - low) : 0.0;
    return LTC_OK;
}

ltc_status ltc_invert_light_confidence(const ltc_invert *inv, uint8_t *cls, float *background, float *object,
                                       ltc_error *err)
{
    size_t v;
    if (!inv || !inv->light)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert light confidence: not initialised");
    if (inv->light_steps == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert light confidence: no light step yet (run a step first)");
    for (v = 0; v < inv->plan.light_vertices; v++) {
        if (cls)
            cls[v] = inv->light_seen[v] >= 1.0f    ? (uint8_t)LTC_INVERT_LIGHT_OBSERVED
                     : inv->light_object[v] >= 1.0f ? (uint8_t)LTC_INVERT_LIGHT_OBJECT
                                                    : (uint8_t)LTC_INVERT_LIGHT_UNCONSTRAINED;
        if (background)
            background[v] = inv->light_seen[v];
        if (object)
            object[v] = inv->light_object[v];
    }
    return LTC_OK;
}

/* ---- the recovered object ----------------------------------------------------------------------------- */

void ltc__invert_copy_material(ltc_invert *inv, float *const texels[LTC_INVERT_CHANNELS])
{
    const size_t X = inv->plan.texel_count;
    size_t i;
    int k;
    for (i = 0; i < X; i++) {
        for (k = 0; k < 3; k++)
            inv->texels[k][i] = texels[k][i];
        inv->texels[3][i] = ltc__invert_clampf(texels[3][i], LTC_INVERT_ROUGHNESS_MIN, 1.0f);
        inv->texels[4][i] = texels[4][i];
        inv->rough0[i] = inv->texels[3][i];
    }
    inv->material_given = 1;
}

/* the arena's offsets of ltc_invert_recovered_mesh, in its order */
static size_t recovered_layout(const ltc_invert *inv, const ltc_mesh *in)
{
    size_t off = 0;
    off = ltc_arena_next(off, sizeof(ltc_material), 0);
    off = ltc_arena_next(off, (size_t)(in->primitive_count ? in->primitive_count : 1u) * sizeof(ltc_primitive), 0);
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE) {
        size_t img = (size_t)inv->cfg.tex_res * inv->cfg.tex_res * 3u * sizeof(float);
        off = ltc_arena_next(off, 2u * sizeof(ltc_image), 0);
        off = ltc_arena_next(off, img, 0);
        off = ltc_arena_next(off, img, 0);
    } else {
        off = ltc_arena_next(off, (size_t)in->vertex_count * 4u * sizeof(float), 0);
        off = ltc_arena_next(off, (size_t)in->vertex_count * 2u * sizeof(float), 0);
    }
    return off;
}

size_t ltc_invert_recovered_mesh_bytes(const ltc_invert *inv, const ltc_mesh *in)
{
    return inv && in ? recovered_layout(inv, in) : SIZE_MAX;
}

ltc_status ltc_invert_recovered_mesh(const ltc_invert *inv, const ltc_mesh *in, unsigned flags, ltc_arena *arena,
                                     ltc_mesh *out, ltc_error *err)
{
    ltc_arena_mark mark;
    ltc_material *mat;
    ltc_primitive *prims;
    ltc_status st;
    uint32_t k;
    if (!inv || !in || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert recovered mesh: NULL argument");
    if (inv->scene->mesh->vertex_count != in->vertex_count || inv->scene->mesh->index_count != in->index_count)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert recovered mesh: not the inverted mesh (%u vertices, %u indices; it has %u, %u)",
                             (unsigned)in->vertex_count, (unsigned)in->index_count,
                             (unsigned)inv->scene->mesh->vertex_count, (unsigned)inv->scene->mesh->index_count);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc(arena, sizeof *mat, 0, (void **)&mat);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, in->primitive_count ? in->primitive_count : 1u, sizeof *prims, 0,
                                   (void **)&prims);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "invert recovered mesh: %zu arena bytes needed", recovered_layout(inv, in));
    }
    ltc_material_default(mat);
    {
        static const char name[] = "recovered";
        memcpy(mat->name, name, sizeof name);
    }
    for (k = 0; k < in->primitive_count; k++) {
        prims[k] = in->primitives[k];
        prims[k].material = 0;
        prims[k].has_colors = prims[k].has_roughness_metallic = 0;
    }
    *out = *in;
    out->primitives = prims;
    out->materials = mat;
    out->material_count = 1;
    out->textures = NULL;
    out->texture_count = 0;
    out->colors = NULL; /* whatever material the input carried is replaced */
    out->roughness_metallic = NULL;
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE) {
        /* texture 0 the base colour, 1 the metallic-roughness, wrapped as the inversion's texels */
        ltc_image *tex;
        size_t i;
        st = ltc_arena_alloc_array(arena, 2, sizeof *tex, 0, (void **)&tex);
        if (st == LTC_OK)
            st = ltc_image_alloc(&tex[0], arena, inv->cfg.tex_res, inv->cfg.tex_res, 3, err);
        if (st == LTC_OK)
            st = ltc_image_alloc(&tex[1], arena, inv->cfg.tex_res, inv->cfg.tex_res, 3, err);
        if (st == LTC_OK)
            st = ltc_invert_textures(inv, &tex[0], &tex[1], err);
        if (st != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            return ltc_error_set(err, st, "invert recovered mesh: %zu arena bytes needed", recovered_layout(inv, in));
        }
        if (flags & LTC_INVERT_RESULT_SRGB) {
            for (i = 0; i < 3u * (size_t)tex[0].width * tex[0].height; i++)
                tex[0].data[i] = ltc_linear_to_srgb(tex[0].data[i]);
            tex[0].encoding = LTC_IMAGE_SRGB;
        }
        mat->base_color_texture.image = 0;
        mat->metallic_roughness_texture.image = 1;
        mat->base_color_texture.wrap_s = mat->metallic_roughness_texture.wrap_s = LTC_INVERT_WRAP_S;
        mat->base_color_texture.wrap_t = mat->metallic_roughness_texture.wrap_t = LTC_INVERT_WRAP_T;
        out->textures = tex;
        out->texture_count = 2;
        return LTC_OK;
    }
    if ((st = ltc_mesh_add_vertex_material(out, arena, err)) != LTC_OK ||
        (st = ltc_invert_vertex_material(inv, out, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st == LTC_ERR_NOMEM ? ltc_error_set(err, st, "invert recovered mesh: %zu arena bytes needed",
                                                   recovered_layout(inv, in))
                                   : st;
    }
    if (flags & LTC_INVERT_RESULT_VIEWER_FACTORS) {
        /* factor x attribute = the fitted value, to within a rounding */
        double mean[2] = {0.0, 0.0};
        size_t v;
        for (v = 0; v < out->vertex_count; v++)
            for (k = 0; k < 2; k++)
                mean[k] += (double)out->roughness_metallic[2u * v + k];
        for (k = 0; k < 2; k++) {
            float f = (float)(mean[k] / (double)(out->vertex_count ? out->vertex_count : 1u));
            if (!(f > 0.0f))
                continue; /* every value 0: a factor of 1 keeps them */
            for (v = 0; v < out->vertex_count; v++)
                out->roughness_metallic[2u * v + k] /= f;
            if (k == 0)
                mat->roughness = f;
            else
                mat->metallic = f;
        }
    }
    return LTC_OK;
}

ltc_status ltc_invert_start_from(ltc_invert *inv, const ltc_mesh *rec, ltc_error *err)
{
    if (!inv || !rec)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert start from: NULL");
    if (inv->plan.domain == LTC_INVERT_DOMAIN_VERTEX)
        return ltc_invert_set_vertex_material(inv, rec, err);
    if (rec->texture_count < 2u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert start from: the mesh has no recovered textures");
    return ltc_invert_set_material(inv, &rec->textures[0], &rec->textures[1], err);
}
