/* core/light.c -- gradation light meshes: the triangle soup the kernels consume and the indexed form with
 * radiance per shared vertex (include/ltcir/light.h). */
#include <math.h>
#include <string.h>

#include "ltcir/light.h"
#include "ltcir/texture.h"
#include "vec.h"
#include "internal.h"

#define SOUP_ARRAYS 21 /* 9 vertex coordinates, 3 constants, 9 slopes */

/* ---- sizes ------------------------------------------------------------------------------------------ */

size_t ltc_icosphere_triangles(unsigned subdiv)
{
    size_t n = 20;
    unsigned k;
    if (subdiv > LTC_ICOSPHERE_MAX_SUBDIV)
        return 0;
    for (k = 0; k < subdiv; k++)
        n *= 4;
    return n;
}

size_t ltc_icosphere_vertices(unsigned subdiv)
{
    size_t t = ltc_icosphere_triangles(subdiv);
    return t ? t / 2 + 2 : 0; /* Euler: V - E + F = 2 with E = 3F/2 */
}

/* the offset after `count` arrays of `n` elements of `size` bytes from offset `off` (SIZE_MAX on overflow) */
static size_t arrays_end(size_t off, int count, size_t n, size_t size)
{
    int k;
    if (off == SIZE_MAX || (size && n > SIZE_MAX / size))
        return SIZE_MAX;
    for (k = 0; k < count; k++) {
        size_t c = ltc_arena_cost(off, n * size, 0);
        if (c > SIZE_MAX - off)
            return SIZE_MAX;
        off += c;
    }
    return off;
}

size_t ltc_light_mesh_bytes(size_t n) { return arrays_end(0, SOUP_ARRAYS, n, sizeof(float)); }

size_t ltc_light_bytes(uint32_t vertex_capacity, uint32_t triangle_capacity)
{
    size_t off = arrays_end(0, 2, (size_t)vertex_capacity * 3u, sizeof(float));
    return arrays_end(off, 1, (size_t)triangle_capacity * 3u, sizeof(uint32_t));
}

static int model_ok(ltc_gradation_model model)
{
    return model == LTC_GRADATION_LINEAR || model == LTC_GRADATION_AFFINE;
}

ltc_status ltc_light_mesh_alloc(ltc_light_mesh *mesh, size_t n, ltc_gradation_model model, ltc_arena *arena,
                                ltc_error *err)
{
    float **arrays[SOUP_ARRAYS];
    ltc_arena_mark mark;
    int k, j;
    if (!mesh || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light mesh: NULL %s", !mesh ? "mesh" : "arena");
    if (!model_ok(model))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light mesh: unknown gradation model %d", (int)model);
    memset(mesh, 0, sizeof *mesh);
    for (k = 0; k < 9; k++)
        arrays[k] = &mesh->vertex[k];
    for (k = 0; k < 3; k++)
        arrays[9 + k] = &mesh->constant[k];
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            arrays[12 + 3 * k + j] = &mesh->slope[k][j];
    mark = ltc_arena_save(arena);
    for (k = 0; k < SOUP_ARRAYS; k++) {
        ltc_status st = ltc_arena_alloc_array(arena, n, sizeof(float), 0, (void **)arrays[k]);
        if (st != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            memset(mesh, 0, sizeof *mesh);
            return ltc_error_set(err, st, "light mesh: %zu triangles need %zu arena bytes, %zu left", n,
                                 ltc_light_mesh_bytes(n), ltc_arena_remaining(arena));
        }
    }
    mesh->triangle_count = n;
    mesh->model = model;
    return LTC_OK;
}

/* ---- the icosphere, walked in one order for both forms ---------------------------------------------- */

/* The 12 vertices (0, +-1, +-phi) and 20 faces of an icosahedron; faces are re-wound counter-clockwise
 * seen from outside by the walker, so this table's orientation does not matter. */
static const float ico_v[12][3] = {
    {-1.0f, 1.618034f, 0.0f}, {1.0f, 1.618034f, 0.0f},  {-1.0f, -1.618034f, 0.0f}, {1.0f, -1.618034f, 0.0f},
    {0.0f, -1.0f, 1.618034f}, {0.0f, 1.0f, 1.618034f},  {0.0f, -1.0f, -1.618034f}, {0.0f, 1.0f, -1.618034f},
    {1.618034f, 0.0f, -1.0f}, {1.618034f, 0.0f, 1.0f},  {-1.618034f, 0.0f, -1.0f}, {-1.618034f, 0.0f, 1.0f},
};
static const unsigned char ico_f[20][3] = {
    {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
    {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1},
};

typedef ltc_status (*ico_emit_fn)(void *ctx, const float *p[3]);

/* Split abc into four (midpoints pushed to the sphere) `depth` times; children keep abc's orientation. The
 * midpoint of an edge is normalize(a + b), the same bits from both of its triangles (+ is commutative). */
static ltc_status ico_subdivide(ico_emit_fn emit, void *ctx, const float a[3], const float b[3],
                                const float c[3], unsigned depth)
{
    float ab[3] = {0.0f, 0.0f, 0.0f}, bc[3] = {0.0f, 0.0f, 0.0f}, ca[3] = {0.0f, 0.0f, 0.0f}, t[3];
    const float *p[3];
    int k;
    ltc_status st;
    if (depth == 0) {
        p[0] = a, p[1] = b, p[2] = c;
        return emit(ctx, p);
    }
    for (k = 0; k < 3; k++)
        t[k] = a[k] + b[k];
    ltc__normalize3(t, ab);
    for (k = 0; k < 3; k++)
        t[k] = b[k] + c[k];
    ltc__normalize3(t, bc);
    for (k = 0; k < 3; k++)
        t[k] = c[k] + a[k];
    ltc__normalize3(t, ca);
    if ((st = ico_subdivide(emit, ctx, a, ab, ca, depth - 1)) != LTC_OK)
        return st;
    if ((st = ico_subdivide(emit, ctx, ab, b, bc, depth - 1)) != LTC_OK)
        return st;
    if ((st = ico_subdivide(emit, ctx, ca, bc, c, depth - 1)) != LTC_OK)
        return st;
    return ico_subdivide(emit, ctx, ab, bc, ca, depth - 1);
}

static ltc_status ico_walk(unsigned subdiv, ico_emit_fn emit, void *ctx)
{
    size_t f;
    for (f = 0; f < 20; f++) {
        float a[3] = {0.0f, 0.0f, 0.0f}, b[3] = {0.0f, 0.0f, 0.0f}, c[3] = {0.0f, 0.0f, 0.0f}, bxc[3];
        ltc_status st;
        ltc__normalize3(ico_v[ico_f[f][0]], a);
        ltc__normalize3(ico_v[ico_f[f][1]], b);
        ltc__normalize3(ico_v[ico_f[f][2]], c);
        ltc__cross3(b, c, bxc);
        st = ltc__dot3(a, bxc) > 0.0f ? ico_subdivide(emit, ctx, a, b, c, subdiv)
                                      : ico_subdivide(emit, ctx, a, c, b, subdiv);
        if (st != LTC_OK)
            return st;
    }
    return LTC_OK;
}

/* triangle i of a soup: vertices and, per channel, the model's fit of the vertex radiances */
static ltc_status soup_put(ltc_light_mesh *m, size_t i, const float *p[3], const float rad[3][3], ltc_error *err)
{
    float tri[3][3];
    int k, ch;
    for (k = 0; k < 3; k++) {
        memcpy(tri[k], p[k], sizeof tri[k]);
        m->vertex[3 * k + 0][i] = p[k][0];
        m->vertex[3 * k + 1][i] = p[k][1];
        m->vertex[3 * k + 2][i] = p[k][2];
    }
    for (ch = 0; ch < 3; ch++) {
        float r[3];
        ltc_gradation L;
        ltc_status st;
        r[0] = rad[0][ch], r[1] = rad[1][ch], r[2] = rad[2][ch];
        st = ltc_gradation_fit((const float(*)[3])tri, r, m->model, &L, err);
        if (st != LTC_OK)
            return st;
        m->constant[ch][i] = L.constant;
        m->slope[ch][0][i] = L.slope[0];
        m->slope[ch][1][i] = L.slope[1];
        m->slope[ch][2][i] = L.slope[2];
    }
    return LTC_OK;
}

static ltc_status radiance_at(ltc_radiance_fn radiance, void *user, const float d[3], float rgb[3], ltc_error *err)
{
    radiance(user, d, rgb);
    if (!ltc__finite3(rgb))
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "light: radiance at direction (%g, %g, %g) is not finite",
                             (double)d[0], (double)d[1], (double)d[2]);
    return LTC_OK;
}

typedef struct soup_ctx {
    ltc_light_mesh *mesh;
    size_t next;
    ltc_radiance_fn radiance;
    void *user;
    ltc_error *err;
} soup_ctx;

static ltc_status soup_emit(void *arg, const float *p[3])
{
    soup_ctx *ctx = (soup_ctx *)arg;
    float rad[3][3];
    int k;
    for (k = 0; k < 3; k++) {
        ltc_status st = radiance_at(ctx->radiance, ctx->user, p[k], rad[k], ctx->err);
        if (st != LTC_OK)
            return st;
    }
    return soup_put(ctx->mesh, ctx->next++, p, (const float(*)[3])rad, ctx->err);
}

ltc_status ltc_light_icosphere(ltc_light_mesh *mesh, unsigned subdiv, ltc_gradation_model model,
                               ltc_radiance_fn radiance, void *user, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark;
    soup_ctx ctx;
    ltc_status st;
    if (!mesh || !radiance || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light icosphere: NULL %s",
                             !mesh ? "mesh" : !radiance ? "radiance callback" : "arena");
    if (subdiv > LTC_ICOSPHERE_MAX_SUBDIV)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light icosphere: subdiv %u outside 0..%u", subdiv,
                             LTC_ICOSPHERE_MAX_SUBDIV);
    mark = ltc_arena_save(arena);
    if ((st = ltc_light_mesh_alloc(mesh, ltc_icosphere_triangles(subdiv), model, arena, err)) != LTC_OK)
        return st;
    ctx.mesh = mesh;
    ctx.next = 0;
    ctx.radiance = radiance;
    ctx.user = user;
    ctx.err = err;
    if ((st = ico_walk(subdiv, soup_emit, &ctx)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(mesh, 0, sizeof *mesh);
    }
    return st;
}

void ltc_light_mesh_radiance(const ltc_light_mesh *mesh, const float d[3], float rgb[3])
{
    size_t i;
    int ch;
    rgb[0] = rgb[1] = rgb[2] = 0.0f;
    if (!mesh)
        return;
    for (i = 0; i < mesh->triangle_count; i++) {
        float a[3], b[3], c[3], t[3];
        int k;
        for (k = 0; k < 3; k++) {
            a[k] = mesh->vertex[k][i];
            b[k] = mesh->vertex[3 + k][i];
            c[k] = mesh->vertex[6 + k][i];
        }
        ltc__cross3(a, b, t);
        if (ltc__dot3(d, t) < 0.0f)
            continue;
        ltc__cross3(b, c, t);
        if (ltc__dot3(d, t) < 0.0f)
            continue;
        ltc__cross3(c, a, t);
        if (ltc__dot3(d, t) < 0.0f)
            continue;
        for (ch = 0; ch < 3; ch++)
            rgb[ch] = mesh->constant[ch][i] + mesh->slope[ch][0][i] * d[0] + mesh->slope[ch][1][i] * d[1] +
                      mesh->slope[ch][2][i] * d[2];
        return;
    }
}

/* ---- the locator ----------------------------------------------------------------------------------- */


static void locator_grid(size_t n, uint32_t *gu, uint32_t *gv)
{
    uint32_t g = (uint32_t)ceilf(sqrtf(0.5f * (float)n));
    *gv = g < 8u ? 8u : g > 1024u ? 1024u : g;
    *gu = 2u * *gv;
}

static void soup_vertex(const ltc_light_mesh *m, size_t i, int k, float v[3])
{
    v[0] = m->vertex[3 * k + 0][i], v[1] = m->vertex[3 * k + 1][i], v[2] = m->vertex[3 * k + 2][i];
}

/* the rows [*r0, *r1] and columns [*c0, *c1] (c1 may exceed gu - 1: they wrap) that triangle i's bounding cap
 * reaches; all columns when the cap reaches a pole */
static void cap_cells(const ltc_light_mesh *m, size_t i, uint32_t gu, uint32_t gv, long *r0, long *r1, long *c0,
                      long *c1)
{
    float v[3][3], c[3] = {0.0f, 0.0f, 0.0f}, cu[3] = {0.0f, 0.0f, 1.0f}, cosr = 1.0f, r, lat, lon, top, bot;
    const float margin = 1e-4f;
    int k;
    for (k = 0; k < 3; k++) {
        soup_vertex(m, i, k, v[k]);
        c[0] += v[k][0], c[1] += v[k][1], c[2] += v[k][2];
    }
    ltc__normalize3(c, cu);
    for (k = 0; k < 3; k++) {
        float u[3] = {0.0f, 0.0f, 1.0f}, d;
        ltc__normalize3(v[k], u);
        d = ltc__dot3(u, cu);
        cosr = d < cosr ? d : cosr;
    }
    r = acosf(cosr < -1.0f ? -1.0f : cosr) + margin;
    lat = asinf(cu[2] > 1.0f ? 1.0f : cu[2] < -1.0f ? -1.0f : cu[2]);
    top = lat + r, bot = lat - r;
    /* row of latitude x: (0.5 - x / pi) gv */
    *r0 = top >= 0.5f * LTC__PI_F ? 0 : (long)floorf((0.5f - top / LTC__PI_F) * (float)gv);
    *r1 = bot <= -0.5f * LTC__PI_F ? (long)gv - 1 : (long)floorf((0.5f - bot / LTC__PI_F) * (float)gv);
    *r0 = *r0 < 0 ? 0 : *r0;
    *r1 = *r1 > (long)gv - 1 ? (long)gv - 1 : *r1;
    if (top >= 0.5f * LTC__PI_F || bot <= -0.5f * LTC__PI_F || r >= 0.5f * LTC__PI_F) {
        *c0 = 0, *c1 = (long)gu - 1;
        return;
    }
    {
        float s = sinf(r) / cosf(lat), half = s >= 1.0f ? LTC__PI_F : asinf(s) + margin, u = 0.5f;
        long a, b;
        float vv;
        ltc_equirect_uv(cu, &u, &vv);
        lon = half / (2.0f * LTC__PI_F); /* the half-width in u */
        if (lon >= 0.5f) {
            *c0 = 0, *c1 = (long)gu - 1;
            return;
        }
        a = (long)floorf((u - lon) * (float)gu);
        b = (long)floorf((u + lon) * (float)gu);
        if (a < 0)
            a += (long)gu, b += (long)gu;
        *c0 = a, *c1 = b;
    }
}

/* count (cells NULL) or list the cell entries of every triangle; returns the number of entries */
static size_t locator_pass(const ltc_light_mesh *m, uint32_t gu, uint32_t gv, uint32_t *start, uint32_t *cells)
{
    size_t i, total = 0;
    for (i = 0; i < m->triangle_count; i++) {
        long r0, r1, c0, c1, r, c;
        cap_cells(m, i, gu, gv, &r0, &r1, &c0, &c1);
        for (r = r0; r <= r1; r++)
            for (c = c0; c <= c1 && c - c0 < (long)gu; c++) {
                size_t cell = (size_t)r * gu + (size_t)(c % (long)gu);
                if (cells)
                    cells[start[cell]++] = (uint32_t)i;
                else if (start)
                    start[cell + 1]++;
                total++;
            }
    }
    return total;
}

/* the entries a locator of n triangles holds at most: 16 per triangle and 2 per cell of the default grid (the
 * meshes measured take 8-10 per triangle at the default grid, docs/light.md) */
static size_t locator_capacity(size_t n)
{
    uint32_t gu, gv;
    locator_grid(n, &gu, &gv);
    return 16u * n + 2u * (size_t)gu * gv;
}

size_t ltc_light_locator_bytes(size_t triangle_count)
{
    uint32_t gu, gv;
    size_t off;
    if (triangle_count > 0x7fffffffu)
        return SIZE_MAX;
    locator_grid(triangle_count, &gu, &gv);
    off = arrays_end(0, 1, (size_t)gu * gv + 1u, sizeof(uint32_t));
    return arrays_end(off, 1, locator_capacity(triangle_count), sizeof(uint32_t));
}

ltc_status ltc_light_locator_build(ltc_light_locator *loc, const ltc_light_mesh *mesh, ltc_arena *arena,
                                   ltc_error *err)
{
    uint32_t gu, gv, gu0, gv0;
    size_t cells, entries, c, cap;
    ltc_arena_mark mark;
    ltc_status st;
    if (!loc || !mesh || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light locator: NULL argument");
    if (mesh->triangle_count > 0x7fffffffu)
        return ltc_error_set(err, LTC_ERR_LIMIT, "light locator: %zu triangles", mesh->triangle_count);
    memset(loc, 0, sizeof *loc);
    locator_grid(mesh->triangle_count, &gu0, &gv0);
    cap = locator_capacity(mesh->triangle_count);
    /* the default grid, or a coarser one when the mesh's caps reach more cells than the capacity holds (long,
     * thin triangles): with one row of two cells a triangle takes at most 2 entries, so one always fits */
    gu = gu0, gv = gv0;
    while ((entries = locator_pass(mesh, gu, gv, NULL, NULL)) > cap && gv > 1u)
        gv = gv / 2u, gu = 2u * gv;
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, (size_t)gu0 * gv0 + 1u, sizeof(uint32_t), 0, (void **)&loc->cell_start);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, cap, sizeof(uint32_t), 0, (void **)&loc->cell_triangles);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(loc, 0, sizeof *loc);
        return ltc_error_set(err, st, "light locator: %zu triangles need %zu arena bytes", mesh->triangle_count,
                             ltc_light_locator_bytes(mesh->triangle_count));
    }
    cells = (size_t)gu * gv;
    memset(loc->cell_start, 0, (cells + 1u) * sizeof(uint32_t));
    locator_pass(mesh, gu, gv, loc->cell_start, NULL); /* counts at [cell + 1] */
    for (c = 0; c < cells; c++)
        loc->cell_start[c + 1] += loc->cell_start[c];
    locator_pass(mesh, gu, gv, loc->cell_start, loc->cell_triangles); /* start[c] ends at start[c + 1] */
    for (c = cells; c > 0; c--)
        loc->cell_start[c] = loc->cell_start[c - 1];
    loc->cell_start[0] = 0;
    loc->mesh = mesh;
    loc->grid_u = gu;
    loc->grid_v = gv;
    return LTC_OK;
}

/* the smallest of the three (unit) edge-plane distances of d from triangle i: >= 0 inside */
static float inside_margin(const ltc_light_mesh *m, size_t i, const float d[3])
{
    float v[3][3], worst = 1.0f;
    int k;
    for (k = 0; k < 3; k++)
        soup_vertex(m, i, k, v[k]);
    for (k = 0; k < 3; k++) {
        float n[3], l;
        ltc__cross3(v[k], v[(k + 1) % 3], n);
        l = sqrtf(ltc__dot3(n, n));
        l = l > 0.0f ? ltc__dot3(n, d) / l : -1.0f;
        worst = l < worst ? l : worst;
    }
    return worst;
}

long ltc_light_locate(const ltc_light_locator *loc, const float d[3])
{
    float u, v, du[3], best_margin = -1.0f;
    long col, row, best = -1;
    uint32_t k, b, e;
    if (!loc || !loc->mesh || !d || !ltc__normalize3(d, du))
        return -1;
    ltc_equirect_uv(du, &u, &v);
    col = (long)floorf(u * (float)loc->grid_u);
    row = (long)floorf((1.0f - v) * (float)loc->grid_v);
    col = col < 0 ? 0 : col >= (long)loc->grid_u ? (long)loc->grid_u - 1 : col;
    row = row < 0 ? 0 : row >= (long)loc->grid_v ? (long)loc->grid_v - 1 : row;
    b = loc->cell_start[(size_t)row * loc->grid_u + (size_t)col];
    e = loc->cell_start[(size_t)row * loc->grid_u + (size_t)col + 1u];
    for (k = b; k < e; k++) {
        uint32_t t = loc->cell_triangles[k];
        float mg = inside_margin(loc->mesh, t, du);
        if (mg >= 0.0f)
            return (long)t;
        if (mg > best_margin)
            best_margin = mg, best = (long)t;
    }
    /* on an edge, rounding may put d outside both neighbours by a few ulps */
    return best_margin > -1e-5f ? best : -1;
}

void ltc_light_locator_radiance(const ltc_light_locator *loc, const float d[3], float rgb[3])
{
    long t = ltc_light_locate(loc, d);
    float du[3];
    int ch;
    rgb[0] = rgb[1] = rgb[2] = 0.0f;
    if (t < 0 || !ltc__normalize3(d, du))
        return;
    for (ch = 0; ch < 3; ch++) {
        const ltc_light_mesh *m = loc->mesh;
        size_t i = (size_t)t;
        rgb[ch] = m->constant[ch][i] + m->slope[ch][0][i] * du[0] + m->slope[ch][1][i] * du[1] +
                  m->slope[ch][2][i] * du[2];
    }
}

/* ---- the indexed form ------------------------------------------------------------------------------- */

ltc_status ltc_light_alloc(ltc_light *light, uint32_t vertex_capacity, uint32_t triangle_capacity,
                           ltc_gradation_model model, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark;
    ltc_status st;
    if (!light || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light: NULL %s", !light ? "light" : "arena");
    if (!model_ok(model))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light: unknown gradation model %d", (int)model);
    memset(light, 0, sizeof *light);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, (size_t)vertex_capacity * 3u, sizeof(float), 0, (void **)&light->direction);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, (size_t)vertex_capacity * 3u, sizeof(float), 0, (void **)&light->radiance);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, (size_t)triangle_capacity * 3u, sizeof(uint32_t), 0,
                                   (void **)&light->triangles);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(light, 0, sizeof *light);
        return ltc_error_set(err, st, "light: %u vertices and %u triangles need %zu arena bytes, %zu left",
                             (unsigned)vertex_capacity, (unsigned)triangle_capacity,
                             ltc_light_bytes(vertex_capacity, triangle_capacity),
                             ltc_arena_remaining(arena));
    }
    light->vertex_capacity = vertex_capacity;
    light->triangle_capacity = triangle_capacity;
    light->model = model;
    return LTC_OK;
}

/* While the icosphere is built, the radiance array (3 * vertex_capacity slots, at least 3 per vertex) holds an
 * open-addressing hash from a direction's bits to its vertex index + 1 (0: empty); it is zeroed afterwards. */
typedef struct indexed_ctx {
    ltc_light *light;
    uint32_t slots;
} indexed_ctx;

static uint32_t slot_get(const ltc_light *l, uint32_t s)
{
    uint32_t v;
    memcpy(&v, &l->radiance[s], sizeof v);
    return v;
}

static void slot_put(ltc_light *l, uint32_t s, uint32_t v) { memcpy(&l->radiance[s], &v, sizeof v); }

static uint32_t vertex_of(indexed_ctx *ctx, const float p[3])
{
    ltc_light *l = ctx->light;
    uint32_t bits[3], h = 2166136261u, s, v;
    int k;
    memcpy(bits, p, sizeof bits);
    for (k = 0; k < 3; k++) {
        h ^= bits[k];
        h *= 16777619u;
        h ^= h >> 15;
    }
    for (s = h % ctx->slots;; s = s + 1 == ctx->slots ? 0 : s + 1) {
        v = slot_get(l, s);
        if (v == 0)
            break;
        if (memcmp(&l->direction[3 * (v - 1)], p, 3 * sizeof(float)) == 0)
            return v - 1;
    }
    v = l->vertex_count++;
    memcpy(&l->direction[3 * v], p, 3 * sizeof(float));
    slot_put(l, s, v + 1);
    return v;
}

static ltc_status indexed_emit(void *arg, const float *p[3])
{
    indexed_ctx *ctx = (indexed_ctx *)arg;
    ltc_light *l = ctx->light;
    uint32_t t = l->triangle_count++;
    int k;
    for (k = 0; k < 3; k++)
        l->triangles[3 * t + k] = vertex_of(ctx, p[k]);
    return LTC_OK;
}

ltc_status ltc_light_set_icosphere(ltc_light *light, unsigned subdiv, ltc_error *err)
{
    indexed_ctx ctx;
    size_t nv = ltc_icosphere_vertices(subdiv), nt = ltc_icosphere_triangles(subdiv);
    if (!light || !light->direction || !light->radiance || !light->triangles)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light icosphere: NULL or unallocated light");
    if (subdiv > LTC_ICOSPHERE_MAX_SUBDIV)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light icosphere: subdiv %u outside 0..%u", subdiv,
                             LTC_ICOSPHERE_MAX_SUBDIV);
    if (light->vertex_capacity < nv || light->triangle_capacity < nt)
        return ltc_error_set(err, LTC_ERR_LIMIT,
                             "light icosphere: subdiv %u needs %zu vertices and %zu triangles, the light holds %u and %u",
                             subdiv, nv, nt, (unsigned)light->vertex_capacity, (unsigned)light->triangle_capacity);
    light->vertex_count = 0;
    light->triangle_count = 0;
    ctx.light = light;
    ctx.slots = 3u * light->vertex_capacity;
    memset(light->radiance, 0, (size_t)ctx.slots * sizeof(float));
    ico_walk(subdiv, indexed_emit, &ctx);
    memset(light->radiance, 0, (size_t)ctx.slots * sizeof(float));
    return LTC_OK;
}

ltc_status ltc_light_sample(ltc_light *light, ltc_radiance_fn radiance, void *user, ltc_error *err)
{
    uint32_t i;
    if (!light || !radiance)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light sample: NULL %s", !light ? "light" : "callback");
    for (i = 0; i < light->vertex_count; i++) {
        ltc_status st = radiance_at(radiance, user, &light->direction[3 * i], &light->radiance[3 * i], err);
        if (st != LTC_OK)
            return st;
    }
    return LTC_OK;
}

static void triangle_vertices(const ltc_light *light, uint32_t t, float v[3][3])
{
    int k;
    for (k = 0; k < 3; k++)
        memcpy(v[k], &light->direction[3 * light->triangles[3 * t + k]], sizeof v[k]);
}

ltc_status ltc_light_gradation_basis(const ltc_light *light, uint32_t t, float basis[4][3], ltc_error *err)
{
    float v[3][3];
    int k;
    if (!light || !basis)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light basis: NULL argument");
    if (t >= light->triangle_count)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light basis: triangle %u of %u", (unsigned)t,
                             (unsigned)light->triangle_count);
    triangle_vertices(light, t, v);
    for (k = 0; k < 3; k++) {
        float unit[3] = {0.0f, 0.0f, 0.0f};
        ltc_gradation L;
        ltc_status st;
        unit[k] = 1.0f;
        if ((st = ltc_gradation_fit((const float(*)[3])v, unit, light->model, &L, err)) != LTC_OK)
            return st;
        basis[0][k] = L.constant;
        basis[1][k] = L.slope[0];
        basis[2][k] = L.slope[1];
        basis[3][k] = L.slope[2];
    }
    return LTC_OK;
}

ltc_status ltc_light_to_mesh(const ltc_light *light, ltc_light_mesh *mesh, size_t mesh_capacity, ltc_error *err)
{
    uint32_t t;
    if (!light || !mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light to mesh: NULL %s", !light ? "light" : "mesh");
    if (mesh_capacity < light->triangle_count)
        return ltc_error_set(err, LTC_ERR_LIMIT, "light to mesh: %u triangles, the mesh holds %zu",
                             (unsigned)light->triangle_count, mesh_capacity);
    if (mesh->model != light->model)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light to mesh: gradation models differ (%d, %d)",
                             (int)light->model, (int)mesh->model);
    for (t = 0; t < light->triangle_count; t++) {
        const float *p[3];
        float rad[3][3];
        int k;
        ltc_status st;
        ltc_error e1;
        for (k = 0; k < 3; k++) {
            uint32_t i = light->triangles[3 * t + k];
            p[k] = &light->direction[3 * i];
            memcpy(rad[k], &light->radiance[3 * i], sizeof rad[k]);
        }
        ltc_error_clear(&e1);
        if ((st = soup_put(mesh, t, p, (const float(*)[3])rad, &e1)) != LTC_OK)
            return ltc_error_set(err, st, "light to mesh: triangle %u: %s", (unsigned)t, e1.message);
    }
    mesh->triangle_count = light->triangle_count;
    return LTC_OK;
}

ltc_status ltc_light_validate(const ltc_light *light, ltc_error *err)
{
    uint32_t i, t;
    if (!light)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light: NULL");
    if (light->vertex_count > light->vertex_capacity || light->triangle_count > light->triangle_capacity)
        return ltc_error_set(err, LTC_ERR_FORMAT, "light: counts %u/%u above capacities %u/%u",
                             (unsigned)light->vertex_count, (unsigned)light->triangle_count,
                             (unsigned)light->vertex_capacity, (unsigned)light->triangle_capacity);
    if ((light->vertex_count && (!light->direction || !light->radiance)) || (light->triangle_count && !light->triangles))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light: NULL arrays");
    if (!model_ok(light->model))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light: unknown gradation model %d", (int)light->model);
    for (i = 0; i < light->vertex_count; i++) {
        const float *d = &light->direction[3 * i], *r = &light->radiance[3 * i];
        float l2 = ltc__dot3(d, d);
        if (!ltc__finite3(d) || !(l2 > 0.9998f && l2 < 1.0002f))
            return ltc_error_set(err, LTC_ERR_FORMAT, "light: vertex %u direction (%g, %g, %g) is not unit", (unsigned)i,
                                 (double)d[0], (double)d[1], (double)d[2]);
        if (!ltc__finite3(r))
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "light: vertex %u radiance is not finite", (unsigned)i);
        if (r[0] < 0.0f || r[1] < 0.0f || r[2] < 0.0f)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light: vertex %u radiance (%g, %g, %g) is negative", (unsigned)i,
                                 (double)r[0], (double)r[1], (double)r[2]);
    }
    for (t = 0; t < light->triangle_count; t++) {
        const uint32_t *tri = &light->triangles[3 * t];
        float v[3][3], e1[3], e2[3], n[3];
        int k;
        if (tri[0] >= light->vertex_count || tri[1] >= light->vertex_count || tri[2] >= light->vertex_count)
            return ltc_error_set(err, LTC_ERR_FORMAT, "light: triangle %u has a vertex index out of range (%u vertices)",
                                 (unsigned)t, (unsigned)light->vertex_count);
        triangle_vertices(light, t, v);
        for (k = 0; k < 3; k++)
            e1[k] = v[1][k] - v[0][k], e2[k] = v[2][k] - v[0][k];
        ltc__cross3(e1, e2, n);
        if (!(ltc__dot3(n, v[0]) > 0.0f))
            return ltc_error_set(err, LTC_ERR_DEGENERATE,
                                 "light: triangle %u is degenerate or wound clockwise seen from outside", (unsigned)t);
    }
    return LTC_OK;
}
