/* tools/ltcir/invert_outputs.c -- what `ltcir invert` and `ltcir demo` show of an inversion besides the material
 * and the light: the confidence (ltc_invert_confidence) as textures and as views of the object, the light's
 * confidence (ltc_invert_light_confidence) as a map, and their summaries (commands.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/invert.h"
#include "ltcir/light_fit.h"
#include "ltcir/ltcir.h"

int invert_confidence_alloc(ltc_invert *inv, invert_confidence *c)
{
    ltc_error err;
    size_t n = ltc_invert_get_plan(inv)->texel_count;
    int k;
    memset(c, 0, sizeof *c);
    ltc_error_clear(&err);
    c->count = n;
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        if (!(c->value[k] = (float *)calloc(n ? n : 1u, sizeof(float)))) {
            fprintf(stderr, "ltcir: out of memory for the confidence\n");
            invert_confidence_free(c);
            return 1;
        }
    if (ltc_invert_confidence(inv, c->value, &err) != LTC_OK) {
        fprintf(stderr, "ltcir: confidence: %s\n", err.message);
        invert_confidence_free(c);
        return 1;
    }
    return 0;
}

void invert_confidence_free(invert_confidence *c)
{
    int k;
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        free(c->value[k]);
        c->value[k] = NULL;
    }
}

/* a texel's three summaries: the base colour's least certain channel, roughness, metallic */
static void summary(const invert_confidence *c, size_t i, float out[3])
{
    float b = c->value[0][i];
    b = c->value[1][i] < b ? c->value[1][i] : b;
    b = c->value[2][i] < b ? c->value[2][i] : b;
    out[0] = b;
    out[1] = c->value[3][i];
    out[2] = c->value[4][i];
}

void invert_confidence_summary(const ltc_invert *inv, const invert_confidence *c, invert_confidence_stats *s)
{
    const float *seen = ltc_invert_get_texel_weights(inv);
    size_t i, n = 0;
    int k;
    memset(s, 0, sizeof *s);
    for (i = 0; i < c->count; i++) {
        float v[3];
        if (!(seen[i] >= LTC_INVERT_SEEN_WEIGHT))
            continue;
        summary(c, i, v);
        for (k = 0; k < 3; k++) {
            s->mean[k] += v[k];
            s->above_half[k] += v[k] >= 0.5f;
        }
        n++;
    }
    s->texels = (uint32_t)n;
    for (k = 0; k < 3; k++) {
        s->mean[k] = n ? s->mean[k] / (double)n : 0.0;
        s->above_half[k] = n ? s->above_half[k] / (double)n : 0.0;
    }
}

/* the confidence as a tex_res x tex_res image: the summary's three values, or the base colour's three channels */
static int confidence_texture(const ltc_invert *inv, const invert_confidence *c, int base, ltc_image *img)
{
    const ltc_invert_config *cfg = ltc_invert_get_config(inv);
    size_t i;
    int k;
    if (ltc_invert_get_plan(inv)->domain != LTC_INVERT_DOMAIN_TEXTURE || img->width != cfg->tex_res ||
        img->height != cfg->tex_res || img->channels < 3)
        return 1;
    for (i = 0; i < c->count; i++) {
        float v[3], *px = img->data + i * img->channels;
        if (base)
            for (k = 0; k < 3; k++)
                v[k] = c->value[k][i];
        else
            summary(c, i, v);
        for (k = 0; k < 3; k++)
            px[k] = v[k];
        if (img->channels == 4)
            px[3] = 1.0f;
    }
    img->encoding = LTC_IMAGE_LINEAR;
    return 0;
}

int invert_confidence_image(const ltc_invert *inv, const invert_confidence *c, ltc_image *img)
{
    return confidence_texture(inv, c, 0, img);
}

int invert_confidence_base_image(const ltc_invert *inv, const invert_confidence *c, ltc_image *img)
{
    return confidence_texture(inv, c, 1, img);
}

int invert_confidence_view(const ltc_scene *scene, const ltc_camera *cam, const ltc_invert *inv,
                           const invert_confidence *c, unsigned supersample, const ltc_port *port, ltc_image *out)
{
    const ltc_invert_plan *plan = ltc_invert_get_plan(inv);
    const ltc_invert_config *cfg = ltc_invert_get_config(inv);
    const ltc_mesh *mesh = scene->mesh;
    tool_arena ta;
    ltc_gbuffer gb;
    ltc_error err;
    uint32_t p;
    ltc_error_clear(&err);
    if (out->width != cam->width || out->height != cam->height || out->channels != 4)
        return 1;
    if (tool_arena_init(&ta, ltc_gbuffer_bytes(cam->width, cam->height, ltc_port_workers(port)) + LTC_ARENA_BASE_ALIGN))
        return 1;
    if (ltc_gbuffer_render(&gb, scene, cam, supersample, port, &ta.arena, &err) != LTC_OK) {
        fprintf(stderr, "ltcir: confidence view: %s\n", err.message);
        tool_arena_free(&ta);
        return 1;
    }
    memset(out->data, 0, (size_t)out->width * out->height * 4u * sizeof(float));
    for (p = 0; p < gb.point_count; p++) {
        uint32_t pix = gb.pixel[p], texel[4];
        float w[4], cov = gb.coverage[pix], v[3] = {0.0f, 0.0f, 0.0f}, *px = out->data + (size_t)pix * 4u;
        int q, k;
        if (!(cov > 0.0f))
            continue;
        if (plan->domain == LTC_INVERT_DOMAIN_TEXTURE)
            ltc_texture_footprint(cfg->tex_res, cfg->tex_res, LTC_INVERT_WRAP_S, LTC_INVERT_WRAP_T, gb.uv[0][p],
                                  gb.uv[1][p], texel, w);
        else {
            for (q = 0; q < 3; q++)
                texel[q] = mesh->indices[3u * (size_t)gb.triangle[p] + (unsigned)q];
            texel[3] = texel[0];
            w[0] = 1.0f - gb.barycentric[0][p] - gb.barycentric[1][p];
            w[1] = gb.barycentric[0][p];
            w[2] = gb.barycentric[1][p];
            w[3] = 0.0f;
        }
        for (q = 0; q < 4; q++) {
            float t[3];
            if (texel[q] >= c->count)
                continue;
            summary(c, texel[q], t);
            for (k = 0; k < 3; k++)
                v[k] += w[q] * t[k];
        }
        for (k = 0; k < 3; k++)
            px[k] = cov * v[k]; /* over black */
        px[3] = cov;
    }
    out->encoding = LTC_IMAGE_LINEAR;
    tool_arena_free(&ta);
    return 0;
}

void invert_light_summary(const ltc_invert *inv, invert_light_stats *s)
{
    const ltc_light *l = ltc_invert_get_light(inv);
    uint8_t *cls = (uint8_t *)malloc(l->vertex_count ? l->vertex_count : 1u);
    ltc_error err;
    uint32_t v;
    memset(s, 0, sizeof *s);
    ltc_error_clear(&err);
    if (!cls || ltc_invert_light_confidence(inv, cls, NULL, NULL, &err) != LTC_OK) {
        free(cls);
        return;
    }
    s->vertices = l->vertex_count;
    for (v = 0; v < l->vertex_count; v++)
        s->count[cls[v] < 3u ? cls[v] : 2u]++;
    free(cls);
}

int invert_light_class_map(const ltc_invert *inv, const ltc_port *port, ltc_image *map)
{
    /* observed white, through the object amber, unconstrained dark red */
    static const float colour[3][3] = {{1.0f, 1.0f, 1.0f}, {1.0f, 0.55f, 0.05f}, {0.35f, 0.0f, 0.0f}};
    const ltc_light *l = ltc_invert_get_light(inv);
    uint8_t *cls = (uint8_t *)malloc(l->vertex_count ? l->vertex_count : 1u);
    tool_arena ta;
    ltc_light copy;
    ltc_error err;
    uint32_t v;
    int k, rc = 1;
    ltc_error_clear(&err);
    memset(&ta, 0, sizeof ta);
    if (!cls || ltc_invert_light_confidence(inv, cls, NULL, NULL, &err) != LTC_OK ||
        tool_arena_init(&ta, ltc_light_bytes(l->vertex_count, l->triangle_count) +
                                 ltc_light_to_equirect_bytes(l->triangle_count, map->width, map->height, 4) +
                                 2u * LTC_ARENA_BASE_ALIGN) ||
        ltc_light_alloc(&copy, l->vertex_count, l->triangle_count, l->model, &ta.arena, &err) != LTC_OK)
        goto done;
    copy.vertex_count = l->vertex_count;
    copy.triangle_count = l->triangle_count;
    memcpy(copy.direction, l->direction, 3u * l->vertex_count * sizeof(float));
    memcpy(copy.triangles, l->triangles, 3u * l->triangle_count * sizeof(uint32_t));
    for (v = 0; v < l->vertex_count; v++)
        for (k = 0; k < 3; k++)
            copy.radiance[3u * v + (uint32_t)k] = colour[cls[v] < 3u ? cls[v] : 2u][k];
    if (ltc_light_to_equirect(&copy, 4, port, &ta.arena, map, &err) != LTC_OK)
        goto done;
    rc = 0;
done:
    if (rc)
        fprintf(stderr, "ltcir: the light's confidence map: %s\n", err.message[0] ? err.message : "out of memory");
    if (ta.block)
        tool_arena_free(&ta);
    free(cls);
    return rc;
}
