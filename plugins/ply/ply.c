/* plugins/ply/ply.c -- PLY (ASCII, binary little / big endian) meshes, written for ltcir from the format's
 * description (Greg Turk's "The PLY Polygon File Format"). Three walks over the body: counting (and checking)
 * everything, then the vertices, then the faces (quads are split by their vertices' positions). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/plugin_file.h"
#include "ltcir/plugin_ply.h"

#define PLY_PLUGIN_VERSION 1u
#define PLY_HEADER_MAX 65536u
#define PLY_MAX_ELEMENTS 32
#define PLY_MAX_PROPS 32
#define PLY_NAME_MAX 32
#define PLY_LIST_MAX 65535u /* the longest list we read through */

enum { T_NONE, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_F32, T_F64 };
static const unsigned type_bytes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
static const double type_max[] = {0, 127.0, 255.0, 32767.0, 65535.0, 2147483647.0, 4294967295.0, 1.0, 1.0};

enum { R_NONE, R_X, R_Y, R_Z, R_NX, R_NY, R_NZ, R_R, R_G, R_B, R_A, R_U, R_V, R_INDICES, R_TEXCOORD };
enum { F_ASCII, F_LE, F_BE };
enum { W_COUNT, W_VERTICES, W_FACES };

typedef struct prop {
    char name[PLY_NAME_MAX];
    int type, list, count_type, role;
} prop;

typedef struct elem {
    char name[PLY_NAME_MAX];
    uint64_t count;
    prop props[PLY_MAX_PROPS];
    int nprops;
    int has_list;
    uint64_t record; /* bytes of a binary record without lists */
} elem;

typedef struct ply {
    const char *name;
    int format;
    elem el[PLY_MAX_ELEMENTS];
    int nel, vertex, face; /* indices into el, -1 when absent */
    const uint8_t *body, *end;
    ltc_error *err;
    const ltc_load_options *opt;
    /* what the vertex element has */
    int has_pos[3], has_n, has_rgb, has_a, has_uv;
    /* results */
    uint64_t triangles;
    ltc_mesh *mesh;
    uint64_t tri_at; /* triangles written */
    int warned_texcoord;
} ply;

static int type_of(const char *s)
{
    static const struct { const char *n; int t; } k[] = {
        {"char", T_I8}, {"int8", T_I8}, {"uchar", T_U8}, {"uint8", T_U8}, {"short", T_I16}, {"int16", T_I16},
        {"ushort", T_U16}, {"uint16", T_U16}, {"int", T_I32}, {"int32", T_I32}, {"uint", T_U32}, {"uint32", T_U32},
        {"float", T_F32}, {"float32", T_F32}, {"double", T_F64}, {"float64", T_F64}};
    size_t i;
    for (i = 0; i < sizeof k / sizeof k[0]; i++)
        if (strcmp(s, k[i].n) == 0)
            return k[i].t;
    return T_NONE;
}

static int vertex_role(const char *n)
{
    static const struct { const char *n; int r; } k[] = {
        {"x", R_X}, {"y", R_Y}, {"z", R_Z}, {"nx", R_NX}, {"ny", R_NY}, {"nz", R_NZ}, {"red", R_R}, {"green", R_G},
        {"blue", R_B}, {"alpha", R_A}, {"r", R_R}, {"g", R_G}, {"b", R_B}, {"a", R_A}, {"diffuse_red", R_R},
        {"diffuse_green", R_G}, {"diffuse_blue", R_B}, {"diffuse_alpha", R_A}, {"s", R_U}, {"t", R_V},
        {"u", R_U}, {"v", R_V}, {"texture_u", R_U}, {"texture_v", R_V}, {"texture_s", R_U}, {"texture_t", R_V}};
    size_t i;
    for (i = 0; i < sizeof k / sizeof k[0]; i++)
        if (strcmp(n, k[i].n) == 0)
            return k[i].r;
    return R_NONE;
}

/* ---- header ------------------------------------------------------------------------------------------- */

static ltc_status header(ply *P, const uint8_t *data, size_t size)
{
    const char *p = (const char *)data, *end;
    size_t lim = size < PLY_HEADER_MAX ? size : PLY_HEADER_MAX;
    int line = 0, have_format = 0, done = 0;
    char buf[512];
    end = p + lim;
    P->nel = 0;
    P->vertex = P->face = -1;
    while (p < end && !done) {
        const char *e = (const char *)memchr(p, '\n', (size_t)(end - p));
        size_t n;
        char *tok[8], *q;
        int nt = 0;
        if (!e)
            return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the header has no end_header within %u bytes", P->name,
                                 PLY_HEADER_MAX);
        n = (size_t)(e - p);
        if (n && p[n - 1] == '\r')
            n--;
        line++;
        if (n >= sizeof buf)
            return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d longer than %zu bytes", P->name, line,
                                 sizeof buf - 1);
        memcpy(buf, p, n);
        buf[n] = 0;
        p = e + 1;
        if (memchr(buf, 0, n))
            return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d holds a NUL byte", P->name, line);
        q = buf;
        while (*q && nt < 8) {
            while (*q == ' ' || *q == '\t')
                q++;
            if (!*q)
                break;
            tok[nt++] = q;
            while (*q && *q != ' ' && *q != '\t')
                q++;
            if (*q)
                *q++ = 0;
        }
        if (line == 1) {
            if (nt != 1 || strcmp(tok[0], "ply") != 0)
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: not a PLY file (the first line is not 'ply')",
                                     P->name);
            continue;
        }
        if (nt == 0)
            continue;
        if (strcmp(tok[0], "comment") == 0 || strcmp(tok[0], "obj_info") == 0)
            continue;
        if (strcmp(tok[0], "format") == 0) {
            if (have_format++ || nt != 3 || strcmp(tok[2], "1.0") != 0)
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: not 'format KIND 1.0' (or twice)",
                                     P->name, line);
            if (strcmp(tok[1], "ascii") == 0)
                P->format = F_ASCII;
            else if (strcmp(tok[1], "binary_little_endian") == 0)
                P->format = F_LE;
            else if (strcmp(tok[1], "binary_big_endian") == 0)
                P->format = F_BE;
            else
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: unknown format '%.40s'", P->name,
                                     line, tok[1]);
        } else if (strcmp(tok[0], "element") == 0) {
            elem *el;
            char *x;
            unsigned long long c;
            if (nt != 3 || strlen(tok[1]) >= PLY_NAME_MAX || !(tok[2][0] >= '0' && tok[2][0] <= '9'))
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: not 'element NAME COUNT'", P->name,
                                     line);
            if (P->nel == PLY_MAX_ELEMENTS)
                return ltc_error_set(P->err, LTC_ERR_LIMIT, "%s: more than %d elements", P->name, PLY_MAX_ELEMENTS);
            c = strtoull(tok[2], &x, 10);
            if (*x || c > (1ull << 40))
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: element count '%.40s'", P->name,
                                     line, tok[2]);
            el = &P->el[P->nel];
            memset(el, 0, sizeof *el);
            strcpy(el->name, tok[1]);
            el->count = c;
            if (strcmp(el->name, "vertex") == 0) {
                if (P->vertex >= 0)
                    return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: two vertex elements", P->name);
                P->vertex = P->nel;
            } else if (strcmp(el->name, "face") == 0) {
                if (P->face >= 0)
                    return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: two face elements", P->name);
                P->face = P->nel;
            }
            P->nel++;
        } else if (strcmp(tok[0], "property") == 0) {
            elem *el;
            prop *pr;
            if (P->nel == 0)
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: a property before any element",
                                     P->name, line);
            el = &P->el[P->nel - 1];
            if (el->nprops == PLY_MAX_PROPS)
                return ltc_error_set(P->err, LTC_ERR_LIMIT, "%s: element %s has more than %d properties", P->name,
                                     el->name, PLY_MAX_PROPS);
            pr = &el->props[el->nprops];
            memset(pr, 0, sizeof *pr);
            if (nt == 5 && strcmp(tok[1], "list") == 0) {
                pr->list = 1;
                pr->count_type = type_of(tok[2]);
                pr->type = type_of(tok[3]);
                if (pr->count_type == T_NONE || pr->count_type >= T_F32 || pr->type == T_NONE ||
                    strlen(tok[4]) >= PLY_NAME_MAX)
                    return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: not 'property list INTTYPE "
                                         "TYPE NAME'", P->name, line);
                strcpy(pr->name, tok[4]);
                el->has_list = 1;
            } else if (nt == 3) {
                pr->type = type_of(tok[1]);
                if (pr->type == T_NONE || strlen(tok[2]) >= PLY_NAME_MAX)
                    return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: not 'property TYPE NAME' with "
                                         "a known type", P->name, line);
                strcpy(pr->name, tok[2]);
                el->record += type_bytes[pr->type];
            } else {
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: not a property", P->name, line);
            }
            el->nprops++;
        } else if (strcmp(tok[0], "end_header") == 0 && nt == 1) {
            done = 1;
        } else {
            return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: header line %d: unknown keyword '%.40s'", P->name, line,
                                 tok[0]);
        }
    }
    if (!done)
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the header has no end_header within %u bytes", P->name,
                             PLY_HEADER_MAX);
    if (!have_format)
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the header has no format line", P->name);
    P->body = (const uint8_t *)p;
    P->end = data + size;
    return LTC_OK;
}

/* roles, and what the vertex and face elements hold */
static ltc_status roles(ply *P)
{
    int i, have[R_TEXCOORD + 1];
    memset(have, 0, sizeof have);
    if (P->vertex < 0)
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: no vertex element", P->name);
    for (i = 0; i < P->el[P->vertex].nprops; i++) {
        prop *pr = &P->el[P->vertex].props[i];
        int r = pr->list ? R_NONE : vertex_role(pr->name);
        if (r != R_NONE && have[r]++)
            r = R_NONE; /* a second property of the same meaning (e.g. both red and diffuse_red): the first */
        pr->role = r;
    }
    if (!have[R_X] || !have[R_Y] || !have[R_Z])
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the vertex element lacks x, y or z", P->name);
    if ((have[R_NX] + have[R_NY] + have[R_NZ]) % 3 != 0)
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the vertex element has only some of nx, ny, nz", P->name);
    if ((have[R_R] + have[R_G] + have[R_B]) % 3 != 0)
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the vertex element has only some of red, green, blue",
                             P->name);
    if (have[R_U] != have[R_V])
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the vertex element has one texture coordinate of two",
                             P->name);
    P->has_n = have[R_NX] > 0;
    P->has_rgb = have[R_R] > 0;
    P->has_a = have[R_A] > 0 && P->has_rgb;
    P->has_uv = have[R_U] > 0;
    if (P->face >= 0) {
        int found = 0;
        for (i = 0; i < P->el[P->face].nprops; i++) {
            prop *pr = &P->el[P->face].props[i];
            if (pr->list && !found && (strcmp(pr->name, "vertex_indices") == 0 || strcmp(pr->name, "vertex_index") == 0)) {
                if (pr->type >= T_F32)
                    return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: face %s is a list of floats", P->name, pr->name);
                pr->role = R_INDICES;
                found = 1;
            } else if (pr->list && strcmp(pr->name, "texcoord") == 0) {
                pr->role = R_TEXCOORD;
            }
        }
        if (!found)
            return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: the face element has no vertex_indices list", P->name);
    }
    return LTC_OK;
}

/* ---- values ------------------------------------------------------------------------------------------- */

typedef struct cur {
    const uint8_t *p, *end;
} cur;

/* the next ASCII token as a number of `type`; 0 with *why set on failure */
static int ascii_value(cur *c, int type, double *out, const char **why)
{
    char tmp[64];
    size_t n = 0;
    char *e;
    while (c->p < c->end && (*c->p == ' ' || *c->p == '\t' || *c->p == '\n' || *c->p == '\r'))
        c->p++;
    while (c->p + n < c->end && !(c->p[n] == ' ' || c->p[n] == '\t' || c->p[n] == '\n' || c->p[n] == '\r')) {
        if (n == sizeof tmp - 1) {
            *why = "a value of more than 63 characters";
            return 0;
        }
        tmp[n] = (char)c->p[n];
        n++;
    }
    if (n == 0) {
        *why = "the data ends early";
        return 0;
    }
    tmp[n] = 0;
    c->p += n;
    if (type < T_F32) {
        long long v;
        const char *d = tmp + (tmp[0] == '-' || tmp[0] == '+');
        if (!(*d >= '0' && *d <= '9')) {
            *why = "an integer is not a whole number";
            return 0;
        }
        v = strtoll(tmp, &e, 10);
        if (*e) {
            /* some writers print integers as 3.0: accept an exact whole number */
            double f = strtod(tmp, &e);
            if (*e || f != floor(f) || fabs(f) > 9e15) {
                *why = "an integer is not a whole number";
                return 0;
            }
            *out = f;
        } else {
            *out = (double)v;
        }
        if (*out < (type == T_I8 ? -128.0 : type == T_I16 ? -32768.0 : type == T_I32 ? -2147483648.0 : 0.0) ||
            *out > type_max[type]) {
            *why = "an integer outside its type's range";
            return 0;
        }
        return 1;
    }
    *out = strtod(tmp, &e);
    if (*e || e == tmp) {
        *why = "a number does not parse";
        return 0;
    }
    return 1;
}

static int binary_value(cur *c, int type, int big, double *out)
{
    uint8_t b[8];
    unsigned k, n = type_bytes[type];
    if ((size_t)(c->end - c->p) < n)
        return 0;
    for (k = 0; k < n; k++)
        b[k] = c->p[big ? n - 1 - k : k];
    c->p += n;
    switch (type) {
    case T_I8: *out = (double)(int8_t)b[0]; break;
    case T_U8: *out = b[0]; break;
    case T_I16: *out = (double)(int16_t)(uint16_t)(b[0] | b[1] << 8); break;
    case T_U16: *out = (double)(uint16_t)(b[0] | b[1] << 8); break;
    case T_I32: *out = (double)(int32_t)((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24); break;
    case T_U32: *out = (double)((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24); break;
    case T_F32: {
        uint32_t u = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
        float f;
        memcpy(&f, &u, 4);
        *out = f;
        break;
    }
    default: {
        uint64_t u = 0;
        double d;
        for (k = 8; k-- > 0;)
            u = u << 8 | b[k];
        memcpy(&d, &u, 8);
        *out = d;
        break;
    }
    }
    return 1;
}

static ltc_status value(ply *P, cur *c, int type, const char *el, uint64_t i, double *out)
{
    const char *why = "the data ends early";
    if (P->format == F_ASCII ? ascii_value(c, type, out, &why) : binary_value(c, type, P->format == F_BE, out))
        return LTC_OK;
    return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: %s %llu: %s", P->name, el, (unsigned long long)i, why);
}

/* ---- the walks ------------------------------------------------------------------------------------------ */

static float len2(const float *a, const float *b)
{
    float d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
}

static ltc_status face(ply *P, int pass, uint64_t i, const double *idx, uint32_t n)
{
    uint32_t k, nv = P->el[P->vertex].count > 0xffffffffu ? 0xffffffffu : (uint32_t)P->el[P->vertex].count;
    uint32_t v[4];
    if (n != 3 && n != 4)
        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: face %llu has %u vertices (triangles and quads are read)",
                             P->name, (unsigned long long)i, n);
    for (k = 0; k < n; k++) {
        if (!(idx[k] >= 0 && idx[k] < nv))
            return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: face %llu vertex index %.0f outside 0..%u", P->name,
                                 (unsigned long long)i, idx[k], nv ? nv - 1 : 0);
        v[k] = (uint32_t)idx[k];
    }
    if (pass == W_COUNT) {
        P->triangles += n - 2u;
        return LTC_OK;
    }
    {
        uint32_t *t = P->mesh->indices + 3u * P->tri_at;
        if (n == 3) {
            t[0] = v[0], t[1] = v[1], t[2] = v[2];
        } else {
            const float *pos = P->mesh->positions;
            if (len2(pos + 3u * v[0], pos + 3u * v[2]) <= len2(pos + 3u * v[1], pos + 3u * v[3])) {
                t[0] = v[0], t[1] = v[1], t[2] = v[2], t[3] = v[0], t[4] = v[2], t[5] = v[3];
            } else {
                t[0] = v[0], t[1] = v[1], t[2] = v[3], t[3] = v[1], t[4] = v[2], t[5] = v[3];
            }
        }
        P->tri_at += n - 2u;
    }
    return LTC_OK;
}

static ltc_status walk(ply *P, int pass)
{
    cur c;
    int e, k;
    ltc_status s;
    c.p = P->body, c.end = P->end;
    for (e = 0; e < P->nel; e++) {
        elem *el = &P->el[e];
        uint64_t i;
        int mine = (pass == W_VERTICES && e == P->vertex) || (pass == W_FACES && e == P->face);
        if (pass != W_COUNT && !mine && P->format != F_ASCII && !el->has_list) {
            c.p += el->count * el->record; /* checked in the counting walk */
            continue;
        }
        if (pass == W_COUNT && P->format != F_ASCII) {
            uint64_t least = el->record;
            for (k = 0; k < el->nprops; k++)
                if (el->props[k].list)
                    least += type_bytes[el->props[k].count_type];
            if (least && el->count > (uint64_t)(c.end - c.p) / least)
                return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: %llu %s records cannot fit the %zu bytes left",
                                     P->name, (unsigned long long)el->count, el->name, (size_t)(c.end - c.p));
            if (!el->has_list) { /* fixed-size records: nothing to check but their room, checked above */
                c.p += el->count * el->record;
                continue;
            }
        } else if (pass == W_COUNT && el->count > (uint64_t)(c.end - c.p) / (2u * (uint64_t)(el->nprops ? el->nprops : 1))) {
            return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: %llu %s records cannot fit the %zu bytes left", P->name,
                                 (unsigned long long)el->count, el->name, (size_t)(c.end - c.p));
        }
        for (i = 0; i < el->count; i++) {
            double vals[R_TEXCOORD + 1];
            memset(vals, 0, sizeof vals);
            vals[R_A] = -1.0;
            for (k = 0; k < el->nprops; k++) {
                prop *pr = &el->props[k];
                if (pr->list) {
                    double cnt, idx[4];
                    uint32_t j, n;
                    if ((s = value(P, &c, pr->count_type, el->name, i, &cnt)) != LTC_OK)
                        return s;
                    if (!(cnt >= 0 && cnt <= PLY_LIST_MAX))
                        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: %s %llu: a %s list of %.0f items", P->name,
                                             el->name, (unsigned long long)i, pr->name, cnt);
                    n = (uint32_t)cnt;
                    if (P->format != F_ASCII && (uint64_t)n * type_bytes[pr->type] > (uint64_t)(c.end - c.p))
                        return ltc_error_set(P->err, LTC_ERR_FORMAT, "%s: %s %llu: its %s list runs past the end",
                                             P->name, el->name, (unsigned long long)i, pr->name);
                    for (j = 0; j < n; j++) {
                        double v;
                        if ((s = value(P, &c, pr->type, el->name, i, &v)) != LTC_OK)
                            return s;
                        if (j < 4)
                            idx[j] = v;
                    }
                    if (e == P->face && pr->role == R_INDICES && (pass == W_COUNT || pass == W_FACES)) {
                        if ((s = face(P, pass, i, idx, n)) != LTC_OK)
                            return s;
                    } else if (e == P->face && pr->role == R_TEXCOORD && pass == W_COUNT && !P->warned_texcoord) {
                        P->warned_texcoord = 1;
                        ltc_load_warn(P->opt, "%s: per-face texcoord lists are not read (texture coordinates per "
                                      "vertex are)", P->name);
                    }
                } else {
                    double v;
                    if ((s = value(P, &c, pr->type, el->name, i, &v)) != LTC_OK)
                        return s;
                    if (pr->role != R_NONE) {
                        if (pr->role >= R_R && pr->role <= R_A)
                            v = pr->type >= T_F32 ? v : v / type_max[pr->type];
                        vals[pr->role] = v;
                    }
                }
            }
            if (pass == W_VERTICES && e == P->vertex) {
                ltc_mesh *m = P->mesh;
                int zup = P->opt && (P->opt->flags & LTC_LOAD_MESH_Z_UP);
                float p[3] = {(float)vals[R_X], (float)vals[R_Y], (float)vals[R_Z]};
                float *o = m->positions + 3u * i;
                if (zup)
                    o[0] = p[0], o[1] = p[1], o[2] = p[2];
                else
                    ltc_gltf_to_world(p, o);
                if (P->has_n) {
                    float n[3] = {(float)vals[R_NX], (float)vals[R_NY], (float)vals[R_NZ]};
                    float *no = m->normals + 3u * i;
                    if (zup)
                        no[0] = n[0], no[1] = n[1], no[2] = n[2];
                    else
                        ltc_gltf_to_world(n, no);
                }
                if (P->has_uv) {
                    m->uvs[2u * i] = (float)vals[R_U];
                    m->uvs[2u * i + 1] = (float)(1.0 - vals[R_V]);
                }
                if (P->has_rgb) {
                    float *col = m->colors + 4u * i;
                    col[0] = ltc_srgb_to_linear((float)vals[R_R]);
                    col[1] = ltc_srgb_to_linear((float)vals[R_G]);
                    col[2] = ltc_srgb_to_linear((float)vals[R_B]);
                    col[3] = P->has_a ? (float)vals[R_A] : 1.0f;
                }
            }
        }
        if (pass == W_FACES && e == P->face)
            return LTC_OK;
        if (pass == W_VERTICES && e == P->vertex)
            return LTC_OK;
    }
    if (pass == W_COUNT && P->format != F_ASCII && c.p != c.end)
        ltc_load_warn(P->opt, "%s: %zu bytes after the last element are ignored", P->name, (size_t)(c.end - c.p));
    return LTC_OK;
}

ltc_status ltc_ply_load_memory(const void *data, size_t size, const char *name, const ltc_load_options *opt,
                               ltc_arena *arena, ltc_mesh *out, ltc_error *err)
{
    ply *P;
    ltc_load_limits lim;
    ltc_status s;
    uint64_t nv;
    ltc_arena_mark mark;
    if (!data || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ply: NULL argument");
    memset(out, 0, sizeof *out);
    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &lim);
    name = name ? name : "ply";
    if ((uint64_t)size > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %zu bytes exceed the file limit", name, size);
    P = (ply *)calloc(1, sizeof *P);
    if (!P)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory", name);
    P->name = name;
    P->err = err;
    P->opt = opt;
    mark = ltc_arena_save(arena);
    if ((s = header(P, (const uint8_t *)data, size)) != LTC_OK || (s = roles(P)) != LTC_OK)
        goto done;
    nv = P->el[P->vertex].count;
    if (nv > lim.max_vertices) {
        s = ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu vertices (at most %u)", name, (unsigned long long)nv,
                          lim.max_vertices);
        goto done;
    }
    if (P->face >= 0 && P->el[P->face].count > lim.max_indices / 3u) {
        s = ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu faces (at most %u triangles)", name,
                          (unsigned long long)P->el[P->face].count, lim.max_indices / 3u);
        goto done;
    }
    if ((s = walk(P, W_COUNT)) != LTC_OK)
        goto done;
    if (P->triangles * 3u > lim.max_indices) {
        s = ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu triangles (at most %u)", name,
                          (unsigned long long)P->triangles, lim.max_indices / 3u);
        goto done;
    }
    s = ltc_mesh_alloc(out, arena, (uint32_t)nv, (uint32_t)(P->triangles * 3u), 1, 0, 0, P->has_n, P->has_uv, err);
    if (s != LTC_OK)
        goto done;
    if (P->has_rgb) {
        void *p = NULL;
        s = ltc_arena_alloc_array(arena, (size_t)nv ? (size_t)nv * 4u : 4u, sizeof(float), 0, &p);
        if (s != LTC_OK) {
            s = ltc_error_set(err, s, "%s: vertex colours do not fit the arena", name);
            goto done;
        }
        out->colors = (float *)p;
        out->primitives[0].has_colors = 1;
    }
    out->primitives[0].first_vertex = 0;
    out->primitives[0].vertex_count = (uint32_t)nv;
    out->primitives[0].first_index = 0;
    out->primitives[0].index_count = (uint32_t)(P->triangles * 3u);
    out->primitives[0].material = -1;
    out->primitives[0].has_normals = (uint32_t)P->has_n;
    out->primitives[0].has_uvs = (uint32_t)P->has_uv;
    P->mesh = out;
    if ((s = walk(P, W_VERTICES)) != LTC_OK)
        goto done;
    if (P->face >= 0 && (s = walk(P, W_FACES)) != LTC_OK)
        goto done;
    ltc_mesh_update_bounds(out);
    if ((s = ltc_mesh_validate(out, err)) != LTC_OK) {
        char msg[LTC_ERROR_MESSAGE_MAX];
        memcpy(msg, err ? err->message : "", err ? sizeof msg : 1);
        s = ltc_error_set(err, s, "%s: %s", name, msg);
        goto done;
    }
    s = ltc_load_check_triangles(opt, name, out, P->face < 0 ? "no face element" : "no faces", err);
done:
    free(P);
    if (s != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(out, 0, sizeof *out);
    }
    return s;
}

/* ---- the plugin ----------------------------------------------------------------------------------------- */

static int ply_probe(void *user, const void *head, size_t n, const char *hint)
{
    (void)user;
    if (n >= 4 && memcmp(head, "ply", 3) == 0 && (((const char *)head)[3] == '\n' || ((const char *)head)[3] == '\r'))
        return 100;
    if (hint) {
        size_t l = strlen(hint);
        if (l >= 4 && (strcmp(hint + l - 4, ".ply") == 0 || strcmp(hint + l - 4, ".PLY") == 0))
            return 10;
    }
    return 0;
}

static ltc_status ply_p_load_memory(void *user, const void *data, size_t size, const ltc_load_options *opt,
                                    ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    memcpy(out->format, "ply", 4);
    return ltc_ply_load_memory(data, size, NULL, opt, arena, &out->mesh, err);
}

static ltc_status ply_p_load_io(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
                                ltc_asset *out, ltc_error *err)
{
    void *data = NULL;
    size_t size = 0;
    ltc_status s;
    (void)user;
    s = ltc_io_read_heap_opt(io, opt, &data, &size, err);
    if (s != LTC_OK)
        return s;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    memcpy(out->format, "ply", 4);
    s = ltc_ply_load_memory(data, size, io->name, opt, arena, &out->mesh, err);
    free(data);
    return s;
}

static const ltc_plugin ply_plugin = {
    LTC_PLUGIN_ABI_VERSION, "ply", PLY_PLUGIN_VERSION, LTC_ASSET_MESH, 0, NULL,
    ply_probe, ply_p_load_memory, ply_p_load_io, NULL};

const ltc_plugin *ltc_plugin_ply(void)
{
    return &ply_plugin;
}
