/* plugins/colmap/colmap.c -- COLMAP's cameras / images files (text and binary) into an ltc_dataset.
 * Written for ltcir from COLMAP's documented formats ("Output Format" of its manual). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/plugin_colmap.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_frame.h"

#define COLMAP_PLUGIN_VERSION 1u
#define COLMAP_LINE_MAX 65536u
#define COLMAP_NAME_MAX 4096u

/* COLMAP's model ids and parameter counts; the five ltcir models first */
enum { M_SIMPLE_PINHOLE, M_PINHOLE, M_SIMPLE_RADIAL, M_RADIAL, M_OPENCV, M_SUPPORTED };
static const char *const model_names[] = {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV",
                                          "OPENCV_FISHEYE", "FULL_OPENCV", "FOV", "SIMPLE_RADIAL_FISHEYE",
                                          "RADIAL_FISHEYE", "THIN_PRISM_FISHEYE"};
static const unsigned model_params[] = {3, 4, 4, 5, 8, 8, 12, 5, 4, 5, 12};
#define MODEL_COUNT 11

typedef struct cam_rec {
    uint32_t id;
    int model;
    uint64_t width, height;
    double p[8];
    uint32_t used;
} cam_rec;

typedef struct img_rec {
    uint32_t id, camera;
    double q[4], t[3];
    char *name;           /* arena */
    uint64_t where;       /* line (text) or byte offset (binary) for messages */
} img_rec;

typedef struct parsed {
    cam_rec *cams;
    uint32_t ncams;
    img_rec *imgs;
    uint32_t nimgs;
    uint64_t points2d;
} parsed;

static void parsed_free(parsed *p)
{
    free(p->cams);
    free(p->imgs);
    memset(p, 0, sizeof *p);
}

static int by_cam_id(const void *a, const void *b)
{
    uint32_t x = ((const cam_rec *)a)->id, y = ((const cam_rec *)b)->id;
    return x < y ? -1 : x > y;
}

static int by_name(const void *a, const void *b)
{
    int c = strcmp(((const img_rec *)a)->name, ((const img_rec *)b)->name);
    if (c)
        return c;
    return ((const img_rec *)a)->id < ((const img_rec *)b)->id ? -1 : ((const img_rec *)a)->id > ((const img_rec *)b)->id;
}

static int by_img_id(const void *a, const void *b)
{
    uint32_t x = ((const img_rec *)a)->id, y = ((const img_rec *)b)->id;
    return x < y ? -1 : x > y;
}

static char *arena_strndup(ltc_arena *arena, const char *s, size_t n)
{
    void *p = NULL;
    if (ltc_arena_alloc_array(arena, n + 1, 1, 1, &p) != LTC_OK)
        return NULL;
    memcpy(p, s, n);
    ((char *)p)[n] = 0;
    return (char *)p;
}

/* ---- text ---------------------------------------------------------------------------------------------- */

typedef struct lines {
    const char *p, *end;
    uint64_t no; /* 1-based number of the line last returned */
} lines;

/* the next line [*s, *e) without its '\n' / "\r\n"; 0 at the end of the data */
static int next_line(lines *l, const char **s, const char **e)
{
    const char *q;
    if (l->p >= l->end)
        return 0;
    q = (const char *)memchr(l->p, '\n', (size_t)(l->end - l->p));
    *s = l->p;
    *e = q ? q : l->end;
    l->p = q ? q + 1 : l->end;
    if (*e > *s && (*e)[-1] == '\r')
        (*e)--;
    l->no++;
    return 1;
}

static int blank_or_comment(const char *s, const char *e)
{
    while (s < e && (*s == ' ' || *s == '\t'))
        s++;
    return s == e || *s == '#';
}

/* tokens of a line copied into buf (NUL-terminated); *tok[i] point into buf */
static int split(char *buf, char **tok, int max)
{
    int n = 0;
    char *p = buf;
    while (*p && n < max) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p)
            break;
        tok[n++] = p;
        while (*p && *p != ' ' && *p != '\t')
            p++;
        if (*p)
            *p++ = 0;
    }
    return n;
}

static int parse_u32(const char *s, uint32_t *out)
{
    char *e;
    unsigned long long v;
    if (!(*s >= '0' && *s <= '9'))
        return 0;
    v = strtoull(s, &e, 10);
    if (*e || v > 0xffffffffull)
        return 0;
    *out = (uint32_t)v;
    return 1;
}

static int parse_double(const char *s, double *out)
{
    char *e;
    double v = strtod(s, &e);
    if (e == s || *e || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

static ltc_status copy_line(const char *s, const char *e, char *buf, const char *file, uint64_t no, ltc_error *err)
{
    size_t n = (size_t)(e - s);
    if (n >= COLMAP_LINE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s line %llu: longer than %u bytes", file, (unsigned long long)no,
                             COLMAP_LINE_MAX - 1u);
    if (memchr(s, 0, n))
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: holds a NUL byte", file, (unsigned long long)no);
    memcpy(buf, s, n);
    buf[n] = 0;
    return LTC_OK;
}

static int model_of(const char *name)
{
    int m;
    for (m = 0; m < MODEL_COUNT; m++)
        if (strcmp(name, model_names[m]) == 0)
            return m;
    return -1;
}

/* room for one more record in a heap array of n, doubling up to `max` records */
static ltc_status grow(void **arr, size_t elem, uint32_t n, uint32_t *cap, uint32_t max, const char *file,
                       const char *what, ltc_error *err)
{
    void *p;
    if (n < *cap)
        return LTC_OK;
    if (n >= max)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: more than %u %s", file, max, what);
    *cap = *cap ? (*cap * 2 < max ? *cap * 2 : max) : (max < 16 ? max : 16);
    p = realloc(*arr, (size_t)*cap * elem);
    if (!p)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory", file);
    *arr = p;
    return LTC_OK;
}

static ltc_status check_camera(const cam_rec *c, const char *file, const char *where, uint64_t no,
                               const ltc_load_limits *lim, ltc_error *err)
{
    unsigned i, np = model_params[c->model];
    if (c->model >= M_SUPPORTED)
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s %s %llu: camera %lu has model %s (supported: "
                             "SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)", file, where,
                             (unsigned long long)no, (unsigned long)c->id, model_names[c->model]);
    if (c->width == 0 || c->height == 0 || c->width > lim->max_image_width || c->height > lim->max_image_height ||
        c->width * c->height > lim->max_image_pixels)
        return ltc_error_set(err, c->width && c->height ? LTC_ERR_LIMIT : LTC_ERR_FORMAT, "%s %s %llu: camera %lu "
                             "is %llux%llu pixels, outside the image limits", file, where, (unsigned long long)no,
                             (unsigned long)c->id, (unsigned long long)c->width, (unsigned long long)c->height);
    for (i = 0; i < np; i++) {
        double v = c->p[i];
        int focal = i == 0 || (i == 1 && (c->model == M_PINHOLE || c->model == M_OPENCV));
        int centre = !focal && i < (c->model == M_PINHOLE || c->model == M_OPENCV ? 4u : 3u);
        if (!isfinite(v) || (focal && !(v > 0 && v < 1e30)) || (centre && !(fabs(v) < 1e30)) ||
            (!focal && !centre && !(fabs(v) <= 1e4)))
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s %s %llu: camera %lu parameter %u is %g (%s)", file, where,
                                 (unsigned long long)no, (unsigned long)c->id, i, v,
                                 focal ? "a focal length: positive" : centre ? "a principal point: finite"
                                                                           : "a distortion: within +-1e4");
    }
    return LTC_OK;
}

static ltc_status text_cameras(const char *data, size_t size, const char *file, const ltc_load_limits *lim,
                               parsed *P, ltc_error *err)
{
    lines l;
    const char *s, *e;
    char *buf = (char *)malloc(COLMAP_LINE_MAX);
    uint32_t cap = 0;
    ltc_status st = LTC_OK;
    if (!buf)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory", file);
    l.p = data, l.end = data + size, l.no = 0;
    while (next_line(&l, &s, &e)) {
        char *tok[16];
        int n, m;
        unsigned i;
        uint32_t w, h;
        cam_rec c;
        if (blank_or_comment(s, e))
            continue;
        if ((st = copy_line(s, e, buf, file, l.no, err)) != LTC_OK)
            break;
        n = split(buf, tok, 16);
        memset(&c, 0, sizeof c);
        if (n < 4 || !parse_u32(tok[0], &c.id)) {
            st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: not CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]", file,
                               (unsigned long long)l.no);
            break;
        }
        if ((m = model_of(tok[1])) < 0) {
            st = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s line %llu: camera %lu has an unknown model '%.40s'", file,
                               (unsigned long long)l.no, (unsigned long)c.id, tok[1]);
            break;
        }
        c.model = m;
        if (!parse_u32(tok[2], &w) || !parse_u32(tok[3], &h)) {
            st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: camera %lu width / height are not whole numbers",
                               file, (unsigned long long)l.no, (unsigned long)c.id);
            break;
        }
        c.width = w, c.height = h;
        if ((unsigned)(n - 4) != model_params[m]) {
            st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: camera %lu (%s) has %d parameters, not %u", file,
                               (unsigned long long)l.no, (unsigned long)c.id, model_names[m], n - 4, model_params[m]);
            break;
        }
        if (m < M_SUPPORTED)
            for (i = 0; i < model_params[m]; i++)
                if (!parse_double(tok[4 + i], &c.p[i])) {
                    st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: camera %lu parameter %u '%.40s' is not a "
                                       "finite number", file, (unsigned long long)l.no, (unsigned long)c.id, i,
                                       tok[4 + i]);
                    break;
                }
        if (st != LTC_OK || (st = check_camera(&c, file, "line", l.no, lim, err)) != LTC_OK)
            break;
        if ((st = grow((void **)&P->cams, sizeof *P->cams, P->ncams, &cap, lim->max_frames, file, "cameras", err)) !=
            LTC_OK)
            break;
        P->cams[P->ncams++] = c;
    }
    free(buf);
    return st;
}

static ltc_status text_images(const char *data, size_t size, const char *file, const ltc_load_limits *lim,
                              ltc_arena *arena, parsed *P, ltc_error *err)
{
    lines l;
    const char *s, *e;
    char *buf = (char *)malloc(COLMAP_LINE_MAX);
    uint32_t cap = 0;
    ltc_status st = LTC_OK;
    if (!buf)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory", file);
    l.p = data, l.end = data + size, l.no = 0;
    while (next_line(&l, &s, &e)) {
        char *tok[10];
        int n, k;
        size_t nl;
        img_rec r;
        const char *ps, *pe;
        if (blank_or_comment(s, e))
            continue;
        if ((st = copy_line(s, e, buf, file, l.no, err)) != LTC_OK)
            break;
        n = split(buf, tok, 9);
        memset(&r, 0, sizeof r);
        r.where = l.no;
        if (n < 9 || !parse_u32(tok[0], &r.id)) {
            st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: not IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME",
                               file, (unsigned long long)l.no);
            break;
        }
        for (k = 0; k < 7; k++)
            if (!parse_double(tok[1 + k], k < 4 ? &r.q[k] : &r.t[k - 4]) || fabs(k < 4 ? r.q[k] : r.t[k - 4]) > 1e30) {
                st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: image %lu %s '%.40s' is not a finite number",
                                   file, (unsigned long long)l.no, (unsigned long)r.id,
                                   k < 4 ? "quaternion component" : "translation component", tok[1 + k]);
                break;
            }
        if (st != LTC_OK)
            break;
        if (!parse_u32(tok[8], &r.camera)) {
            st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: image %lu CAMERA_ID '%.40s' is not a whole number",
                               file, (unsigned long long)l.no, (unsigned long)r.id, tok[8]);
            break;
        }
        /* the name: the rest of the raw line after CAMERA_ID (it may hold blanks), trailing blanks dropped */
        {
            const char *q = s;
            int field = 0;
            while (q < e && field < 9) {
                while (q < e && (*q == ' ' || *q == '\t'))
                    q++;
                while (q < e && *q != ' ' && *q != '\t')
                    q++;
                field++;
            }
            while (q < e && (*q == ' ' || *q == '\t'))
                q++;
            pe = e;
            while (pe > q && (pe[-1] == ' ' || pe[-1] == '\t'))
                pe--;
            ps = q;
        }
        nl = (size_t)(pe - ps);
        if (nl == 0 || nl > COLMAP_NAME_MAX) {
            st = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: image %lu NAME is empty or longer than %u", file,
                               (unsigned long long)l.no, (unsigned long)r.id, COLMAP_NAME_MAX);
            break;
        }
        r.name = arena_strndup(arena, ps, nl);
        if (!r.name) {
            st = ltc_error_set(err, LTC_ERR_NOMEM, "%s line %llu: image name does not fit the arena", file,
                               (unsigned long long)l.no);
            break;
        }
        /* the points line that follows, whatever it holds (it may be empty), counted not kept */
        if (next_line(&l, &s, &e)) {
            uint64_t tokens = 0;
            const char *q = s;
            while (q < e) {
                while (q < e && (*q == ' ' || *q == '\t'))
                    q++;
                if (q < e)
                    tokens++;
                while (q < e && *q != ' ' && *q != '\t')
                    q++;
            }
            P->points2d += tokens / 3;
        }
        if ((st = grow((void **)&P->imgs, sizeof *P->imgs, P->nimgs, &cap, lim->max_frames, file, "images", err)) !=
            LTC_OK)
            break;
        P->imgs[P->nimgs++] = r;
    }
    free(buf);
    return st;
}

/* ---- binary (little-endian) ------------------------------------------------------------------------- */

typedef struct bin {
    const uint8_t *p;
    size_t n, o;
} bin;

static int get(bin *b, void *dst, size_t k)
{
    if (b->n - b->o < k)
        return 0;
    memcpy(dst, b->p + b->o, k);
    b->o += k;
    return 1;
}

static uint64_t le64(const uint8_t *p)
{
    uint64_t v = 0;
    int i;
    for (i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    return v;
}

static int get_u64(bin *b, uint64_t *v)
{
    uint8_t t[8];
    if (!get(b, t, 8))
        return 0;
    *v = le64(t);
    return 1;
}

static int get_u32(bin *b, uint32_t *v)
{
    uint8_t t[4];
    if (!get(b, t, 4))
        return 0;
    *v = (uint32_t)t[0] | (uint32_t)t[1] << 8 | (uint32_t)t[2] << 16 | (uint32_t)t[3] << 24;
    return 1;
}

static int get_f64(bin *b, double *v)
{
    uint64_t u;
    if (!get_u64(b, &u))
        return 0;
    memcpy(v, &u, 8);
    return 1;
}

static ltc_status bin_cameras(const uint8_t *data, size_t size, const char *file, const ltc_load_limits *lim,
                              parsed *P, ltc_error *err)
{
    bin b;
    uint64_t n, i;
    b.p = data, b.n = size, b.o = 0;
    if (!get_u64(&b, &n))
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %zu bytes, too short for the camera count", file, size);
    if (n > lim->max_frames)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu cameras (at most %u)", file, (unsigned long long)n,
                             lim->max_frames);
    if (n * 24u > size - 8u) /* each record is at least id, model, width, height */
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %llu cameras cannot fit its %zu bytes", file,
                             (unsigned long long)n, size);
    P->cams = (cam_rec *)calloc(n ? (size_t)n : 1u, sizeof *P->cams);
    if (!P->cams)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory", file);
    for (i = 0; i < n; i++) {
        cam_rec *c = &P->cams[i];
        uint64_t at = b.o;
        uint32_t model;
        unsigned k;
        ltc_status st;
        if (!get_u32(&b, &c->id) || !get_u32(&b, &model) || !get_u64(&b, &c->width) || !get_u64(&b, &c->height))
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: camera record %llu (byte %llu) runs past the end", file,
                                 (unsigned long long)i, (unsigned long long)at);
        if (model >= MODEL_COUNT)
            return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: camera %lu (record %llu) has an unknown model id %lu",
                                 file, (unsigned long)c->id, (unsigned long long)i, (unsigned long)model);
        c->model = (int)model;
        for (k = 0; k < model_params[model]; k++) {
            double v;
            if (!get_f64(&b, &v))
                return ltc_error_set(err, LTC_ERR_FORMAT, "%s: camera %lu (record %llu) parameters run past the end",
                                     file, (unsigned long)c->id, (unsigned long long)i);
            if (k < 8)
                c->p[k] = v;
        }
        if ((st = check_camera(c, file, "record", i, lim, err)) != LTC_OK)
            return st;
        P->ncams++;
    }
    if (b.o != size)
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %zu bytes after the last camera", file, size - b.o);
    return LTC_OK;
}

static ltc_status bin_images(const uint8_t *data, size_t size, const char *file, const ltc_load_limits *lim,
                             ltc_arena *arena, parsed *P, ltc_error *err)
{
    bin b;
    uint64_t n, i;
    b.p = data, b.n = size, b.o = 0;
    if (!get_u64(&b, &n))
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %zu bytes, too short for the image count", file, size);
    if (n > lim->max_frames)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu images (at most %u)", file, (unsigned long long)n,
                             lim->max_frames);
    if (n * 74u > size - 8u) /* id, q, t, camera id, a name of 1 + NUL, the point count */
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %llu images cannot fit its %zu bytes", file,
                             (unsigned long long)n, size);
    P->imgs = (img_rec *)calloc(n ? (size_t)n : 1u, sizeof *P->imgs);
    if (!P->imgs)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory", file);
    for (i = 0; i < n; i++) {
        img_rec *r = &P->imgs[i];
        uint64_t at = b.o, np;
        const uint8_t *nul;
        size_t nl;
        int k;
        r->where = at;
        if (!get_u32(&b, &r->id))
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: image record %llu (byte %llu) runs past the end", file,
                                 (unsigned long long)i, (unsigned long long)at);
        for (k = 0; k < 7; k++) {
            double v;
            if (!get_f64(&b, &v))
                return ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (record %llu) runs past the end", file,
                                     (unsigned long)r->id, (unsigned long long)i);
            if (!isfinite(v) || fabs(v) > 1e30)
                return ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (record %llu) %s is not a finite number",
                                     file, (unsigned long)r->id, (unsigned long long)i,
                                     k < 4 ? "a quaternion component" : "a translation component");
            if (k < 4)
                r->q[k] = v;
            else
                r->t[k - 4] = v;
        }
        if (!get_u32(&b, &r->camera))
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (record %llu) runs past the end", file,
                                 (unsigned long)r->id, (unsigned long long)i);
        nul = (const uint8_t *)memchr(b.p + b.o, 0, b.n - b.o < COLMAP_NAME_MAX + 1 ? b.n - b.o : COLMAP_NAME_MAX + 1);
        if (!nul)
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (record %llu) name has no end within %u bytes",
                                 file, (unsigned long)r->id, (unsigned long long)i, COLMAP_NAME_MAX);
        nl = (size_t)(nul - (b.p + b.o));
        if (nl == 0)
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (record %llu) has an empty name", file,
                                 (unsigned long)r->id, (unsigned long long)i);
        r->name = arena_strndup(arena, (const char *)b.p + b.o, nl);
        if (!r->name)
            return ltc_error_set(err, LTC_ERR_NOMEM, "%s: image names do not fit the arena", file);
        b.o += nl + 1;
        if (!get_u64(&b, &np) || np > (b.n - b.o) / 24u)
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (%s) lists more 2D points than the file holds",
                                 file, (unsigned long)r->id, r->name);
        b.o += (size_t)np * 24u;
        P->points2d += np;
        P->nimgs++;
    }
    if (b.o != size)
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %zu bytes after the last image", file, size - b.o);
    return LTC_OK;
}

/* ---- geometry ----------------------------------------------------------------------------------------- */

static void mat3_mul(const double a[9], const double b[9], double c[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* the rotation taking unit vector a onto +Z (the smallest one; a half turn about X for a = -Z) */
static void rotation_to_z(const double a[3], double R[9])
{
    double c = a[2], vx = a[1], vy = -a[0]; /* v = a x z = (a1, -a0, 0) */
    int i;
    for (i = 0; i < 9; i++)
        R[i] = i % 4 == 0 ? 1.0 : 0.0;
    if (c < -1.0 + 1e-12) {
        R[4] = -1.0, R[8] = -1.0;
        return;
    }
    {
        double f = 1.0 / (1.0 + c);
        /* R = I + [v]x + [v]x^2 / (1 + c), v = (vx, vy, 0) */
        R[0] = 1.0 - vy * vy * f, R[1] = vx * vy * f, R[2] = vy;
        R[3] = vx * vy * f, R[4] = 1.0 - vx * vx * f, R[5] = -vx;
        R[6] = -vy, R[7] = vx, R[8] = 1.0 - (vx * vx + vy * vy) * f;
    }
}

/* ---- the dataset ---------------------------------------------------------------------------------------- */

/* the mask of image `name` in the mask folder (COLMAP's convention: NAME.png), if it is there: 1 and its name */
static int mask_of(const ltc_io *masks, const char *name, char *mname, size_t n)
{
    ltc_io probe;
    ltc_error e;
    if (!masks || !masks->open)
        return 0;
    ltc_error_clear(&e);
    snprintf(mname, n, "%s.png", name);
    if (masks->open(masks->user, mname, &probe, &e) != LTC_OK)
        return 0;
    if (probe.close)
        probe.close(&probe);
    return 1;
}

ltc_status ltc_colmap_load_memory(const void *cameras, size_t cameras_size, const void *images_file,
                                  size_t images_size, int binary, const char *const names[2], const ltc_io *images,
                                  const ltc_io *masks, ltc_colmap_options *copt, const ltc_load_options *opt,
                                  ltc_arena *arena, ltc_dataset *out, ltc_colmap_summary *summary, ltc_error *err)
{
    const char *cf = names && names[0] ? names[0] : binary ? "cameras.bin" : "cameras.txt";
    const char *imf = names && names[1] ? names[1] : binary ? "images.bin" : "images.txt";
    ltc_load_limits lim;
    parsed P;
    ltc_status s = LTC_OK;
    double S[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, T[3] = {0, 0, 0}, U[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, W[9];
    double scale = 1.0;
    uint32_t i, k, width = 0, height = 0, nmasks = 0;
    int skip, same = 1;
    void *p = NULL;
    ltc_colmap_summary sum;
    if (!cameras || !images_file || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "colmap: NULL argument");
    memset(out, 0, sizeof *out);
    memset(&P, 0, sizeof P);
    memset(&sum, 0, sizeof sum);
    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &lim);
    skip = opt && (opt->flags & LTC_LOAD_SKIP_FRAMES);
    if ((uint64_t)cameras_size > lim.max_file_bytes || (uint64_t)images_size > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "colmap: %s exceeds the file limit",
                             (uint64_t)cameras_size > lim.max_file_bytes ? cf : imf);
    if (!skip && (!images || !images->open))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "colmap: loading frames needs the image folder (io->open)");
    if (copt && copt->world_up > LTC_WORLD_UP_AUTO)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "colmap: world_up %u is not an ltc_world_up",
                             (unsigned)copt->world_up);
    if (copt && copt->has_similarity) {
        const double *m = copt->similarity;
        double det;
        for (i = 0; i < 16; i++)
            if (!isfinite(m[i]))
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "colmap: similarity[%u] is not finite", i);
        for (i = 0; i < 3; i++) {
            for (k = 0; k < 3; k++)
                S[3 * i + k] = m[4 * i + k];
            T[i] = m[4 * i + 3];
        }
        det = S[0] * (S[4] * S[8] - S[5] * S[7]) - S[1] * (S[3] * S[8] - S[5] * S[6]) + S[2] * (S[3] * S[7] - S[4] * S[6]);
        if (!(det > 0))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "colmap: the similarity's determinant is %g (a rotation "
                                 "times a positive scale has a positive one)", det);
        scale = cbrt(det);
    }
    if (binary) {
        s = bin_cameras((const uint8_t *)cameras, cameras_size, cf, &lim, &P, err);
        if (s == LTC_OK)
            s = bin_images((const uint8_t *)images_file, images_size, imf, &lim, arena, &P, err);
    } else {
        s = text_cameras((const char *)cameras, cameras_size, cf, &lim, &P, err);
        if (s == LTC_OK)
            s = text_images((const char *)images_file, images_size, imf, &lim, arena, &P, err);
    }
    if (s != LTC_OK)
        goto done;
    if (P.nimgs == 0) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "colmap: %s lists no image", imf);
        goto done;
    }
    if (P.ncams) /* qsort / bsearch take no NULL array, even empty */
        qsort(P.cams, P.ncams, sizeof *P.cams, by_cam_id);
    for (i = 1; i < P.ncams; i++)
        if (P.cams[i].id == P.cams[i - 1].id) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: camera id %lu appears twice", cf, (unsigned long)P.cams[i].id);
            goto done;
        }
    qsort(P.imgs, P.nimgs, sizeof *P.imgs, by_img_id);
    for (i = 1; i < P.nimgs; i++)
        if (P.imgs[i].id == P.imgs[i - 1].id) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: image id %lu appears twice (%s, %s)", imf,
                              (unsigned long)P.imgs[i].id, P.imgs[i - 1].name, P.imgs[i].name);
            goto done;
        }
    qsort(P.imgs, P.nimgs, sizeof *P.imgs, by_name);
    for (i = 1; i < P.nimgs; i++)
        if (strcmp(P.imgs[i].name, P.imgs[i - 1].name) == 0) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: image name '%s' appears twice (images %lu and %lu)", imf,
                              P.imgs[i].name, (unsigned long)P.imgs[i - 1].id, (unsigned long)P.imgs[i].id);
            goto done;
        }
    s = ltc_arena_calloc(arena, P.nimgs, sizeof(ltc_frame), 0, &p);
    if (s != LTC_OK) {
        s = ltc_error_set(err, s, "colmap: %lu frames do not fit the arena", (unsigned long)P.nimgs);
        goto done;
    }
    out->frames = (ltc_frame *)p;
    /* the up rotation needs every camera's orientation first (AUTO); the others are fixed */
    if (copt && copt->world_up == LTC_WORLD_UP_Y) {
        static const double y[9] = {1, 0, 0, 0, 0, -1, 0, 1, 0}; /* (x, y, z) -> (x, -z, y) */
        memcpy(U, y, sizeof U);
    } else if (copt && copt->world_up == LTC_WORLD_UP_NEG_Y) {
        static const double ny[9] = {1, 0, 0, 0, 0, 1, 0, -1, 0}; /* (x, y, z) -> (x, z, -y) */
        memcpy(U, ny, sizeof U);
    }
    {
        double up[3] = {0, 0, 0}, len;
        for (i = 0; i < P.nimgs; i++) {
            img_rec *r = &P.imgs[i];
            double qn = sqrt(r->q[0] * r->q[0] + r->q[1] * r->q[1] + r->q[2] * r->q[2] + r->q[3] * r->q[3]);
            double w, x, y, z, R[9], Rt[9], SR[9];
            if (!(qn > 1e-12)) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (%s) has a zero quaternion", imf,
                                  (unsigned long)r->id, r->name);
                goto done;
            }
            w = r->q[0] / qn, x = r->q[1] / qn, y = r->q[2] / qn, z = r->q[3] / qn;
            R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - w * z), R[2] = 2 * (x * z + w * y);
            R[3] = 2 * (x * y + w * z), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - w * x);
            R[6] = 2 * (x * z - w * y), R[7] = 2 * (y * z + w * x), R[8] = 1 - 2 * (x * x + y * y);
            for (k = 0; k < 9; k++)
                Rt[k] = R[3 * (k % 3) + k / 3];
            /* the camera's up (COLMAP's -Y) in the mesh frame: -(Q R^T) e_y, Q = S / scale */
            for (k = 0; k < 9; k++)
                SR[k] = S[k] / scale;
            {
                double QRt[9];
                mat3_mul(SR, Rt, QRt);
                up[0] -= QRt[1], up[1] -= QRt[4], up[2] -= QRt[7];
            }
            r->q[0] = w, r->q[1] = x, r->q[2] = y, r->q[3] = z;
        }
        if (copt && copt->world_up == LTC_WORLD_UP_AUTO) {
            len = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]) / P.nimgs;
            if (!(len >= 0.2)) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "colmap: the cameras share no up direction (their mean up "
                                  "vector has length %.3f < 0.2): choose the world's up", len);
                goto done;
            }
            for (k = 0; k < 3; k++)
                up[k] /= len * P.nimgs;
            rotation_to_z(up, U);
        }
    }
    mat3_mul(U, S, W); /* world = U (S x + T) */
    if (copt) {
        double UT[3];
        for (k = 0; k < 3; k++)
            UT[k] = U[3 * k] * T[0] + U[3 * k + 1] * T[1] + U[3 * k + 2] * T[2];
        memset(copt->applied, 0, sizeof copt->applied);
        for (i = 0; i < 3; i++) {
            for (k = 0; k < 3; k++)
                copt->applied[4 * i + k] = W[3 * i + k];
            copt->applied[4 * i + 3] = UT[i];
        }
        copt->applied[15] = 1.0;
    }
    for (i = 0; i < P.nimgs; i++) {
        img_rec *r = &P.imgs[i];
        ltc_frame *f = &out->frames[i];
        cam_rec key, *c;
        double w = r->q[0], x = r->q[1], y = r->q[2], z = r->q[3], R[9], Rt[9], M[9], C[3], Cw[3];
        float fx, fy, cx, cy, dist[4] = {0, 0, 0, 0};
        char mname[COLMAP_NAME_MAX + 8];
        key.id = r->camera;
        c = P.ncams ? (cam_rec *)bsearch(&key, P.cams, P.ncams, sizeof *P.cams, by_cam_id) : NULL;
        if (!c) {
            if (binary)
                s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: image %lu (%s) uses camera %lu, which %s lacks", imf,
                                  (unsigned long)r->id, r->name, (unsigned long)r->camera, cf);
            else
                s = ltc_error_set(err, LTC_ERR_FORMAT, "%s line %llu: image %lu (%s) uses camera %lu, which %s lacks",
                                  imf, (unsigned long long)r->where, (unsigned long)r->id, r->name,
                                  (unsigned long)r->camera, cf);
            goto done;
        }
        c->used = 1;
        if (c->model < M_SUPPORTED)
            sum.model_frames[c->model]++;
        switch (c->model) {
        case M_SIMPLE_PINHOLE: fx = fy = (float)c->p[0], cx = (float)c->p[1], cy = (float)c->p[2]; break;
        case M_PINHOLE: fx = (float)c->p[0], fy = (float)c->p[1], cx = (float)c->p[2], cy = (float)c->p[3]; break;
        case M_SIMPLE_RADIAL:
            fx = fy = (float)c->p[0], cx = (float)c->p[1], cy = (float)c->p[2], dist[0] = (float)c->p[3];
            break;
        case M_RADIAL:
            fx = fy = (float)c->p[0], cx = (float)c->p[1], cy = (float)c->p[2];
            dist[0] = (float)c->p[3], dist[1] = (float)c->p[4];
            break;
        default: /* OPENCV */
            fx = (float)c->p[0], fy = (float)c->p[1], cx = (float)c->p[2], cy = (float)c->p[3];
            for (k = 0; k < 4; k++)
                dist[k] = (float)c->p[4 + k];
            break;
        }
        s = ltc_camera_intrinsics(&f->camera, (uint32_t)c->width, (uint32_t)c->height, 0.0f, fx, fy, 1.0f, 1.0f, err);
        if (s != LTC_OK)
            goto done;
        f->camera.cx = cx, f->camera.cy = cy; /* as given, whatever their sign */
        memcpy(f->camera.distortion, dist, sizeof dist);
        R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - w * z), R[2] = 2 * (x * z + w * y);
        R[3] = 2 * (x * y + w * z), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - w * x);
        R[6] = 2 * (x * z - w * y), R[7] = 2 * (y * z + w * x), R[8] = 1 - 2 * (x * x + y * y);
        for (k = 0; k < 9; k++)
            Rt[k] = R[3 * (k % 3) + k / 3];
        for (k = 0; k < 3; k++) /* centre C = -R^T t */
            C[k] = -(Rt[3 * k] * r->t[0] + Rt[3 * k + 1] * r->t[1] + Rt[3 * k + 2] * r->t[2]);
        {
            double Q[9], UQ[9];
            for (k = 0; k < 9; k++)
                Q[k] = S[k] / scale;
            mat3_mul(U, Q, UQ);
            mat3_mul(UQ, Rt, M); /* world axes of COLMAP's camera */
        }
        for (k = 0; k < 3; k++) /* centre: U (S C + T) */
            Cw[k] = S[3 * k] * C[0] + S[3 * k + 1] * C[1] + S[3 * k + 2] * C[2] + T[k];
        for (k = 0; k < 3; k++) {
            double cw = U[3 * k] * Cw[0] + U[3 * k + 1] * Cw[1] + U[3 * k + 2] * Cw[2];
            f->camera.c2w[4 * k + 0] = (float)M[3 * k + 0];
            f->camera.c2w[4 * k + 1] = (float)-M[3 * k + 1]; /* COLMAP's +Y is down, ltcir's up */
            f->camera.c2w[4 * k + 2] = (float)-M[3 * k + 2]; /* COLMAP looks down +Z, ltcir down -Z */
            f->camera.c2w[4 * k + 3] = (float)cw;
        }
        f->camera.c2w[12] = f->camera.c2w[13] = f->camera.c2w[14] = 0.0f;
        f->camera.c2w[15] = 1.0f;
        if ((s = ltc_camera_validate(&f->camera, err)) != LTC_OK) {
            char msg[LTC_ERROR_MESSAGE_MAX];
            memcpy(msg, err ? err->message : "", err ? sizeof msg : 1);
            s = ltc_error_set(err, s, "colmap: image %lu (%s): %s", (unsigned long)r->id, r->name, msg);
            goto done;
        }
        f->file_path = r->name;
        mname[0] = '\0';
        if (!skip) {
            if (!ltc_path_is_contained(r->name)) {
                s = ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: image %lu name '%s' is absolute or leaves the image "
                                  "folder", imf, (unsigned long)r->id, r->name);
                goto done;
            }
            f->resolved_path = r->name;
            if ((s = ltc_frame_load_image(images, r->name, opt, arena, f, err)) != LTC_OK)
                goto done;
            if (f->image.width != c->width || f->image.height != c->height) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "%s is %ux%u, its camera %lu in %s is %llux%llu", r->name,
                                  f->image.width, f->image.height, (unsigned long)c->id, cf,
                                  (unsigned long long)c->width, (unsigned long long)c->height);
                goto done;
            }
            if (mask_of(masks, r->name, mname, sizeof mname)) {
                if ((s = ltc_frame_load_mask(masks, mname, opt, arena, f, err)) != LTC_OK)
                    goto done;
                nmasks++;
            }
            if (!f->mask.data && opt && (opt->flags & LTC_LOAD_ALPHA_MASK) &&
                (s = ltc_frame_mask_from_alpha(f, arena, err)) != LTC_OK)
                goto done;
        } else if (opt->flags & LTC_LOAD_RESOLVE_FRAMES) { /* found, not read: the name, and the mask if it exists */
            if (!ltc_path_is_contained(r->name)) {
                s = ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: image %lu name '%s' is absolute or leaves the image "
                                  "folder", imf, (unsigned long)r->id, r->name);
                goto done;
            }
            f->resolved_path = r->name;
            if (mask_of(masks, r->name, mname, sizeof mname)) {
                size_t ml = strlen(mname);
                void *mp;
                if ((s = ltc_arena_alloc_array(arena, ml + 1u, 1, 1, &mp)) != LTC_OK) {
                    s = ltc_error_set(err, s, "colmap: mask names do not fit the arena");
                    goto done;
                }
                memcpy(mp, mname, ml + 1u);
                f->mask_path = (char *)mp;
                nmasks++;
            }
        }
        if (i == 0)
            width = f->camera.width, height = f->camera.height;
        else if (f->camera.width != width || f->camera.height != height)
            same = 0;
    }
    out->frame_count = P.nimgs;
    out->width = same ? width : 0;
    out->height = same ? height : 0;
    out->camera_angle_x = out->frames[0].camera.camera_angle_x;
    sum.binary = binary != 0;
    sum.cameras = P.ncams;
    for (i = 0; i < P.ncams; i++)
        sum.unused_cameras += !P.cams[i].used;
    sum.points2d = P.points2d;
    sum.masks = nmasks;
    if (summary)
        *summary = sum;
done:
    parsed_free(&P);
    if (s != LTC_OK)
        memset(out, 0, sizeof *out);
    return s;
}

/* ---- similarity files ------------------------------------------------------------------------------- */

ltc_status ltc_similarity_parse(const void *text, size_t n, const char *name, double m[16], ltc_error *err)
{
    const char *p = (const char *)text, *end = p + n;
    double v[17];
    int count = 0, i, j, k;
    double S[9], scale, det;
    if (!text || !m)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "similarity: NULL argument");
    name = name ? name : "similarity";
    while (p < end) {
        char tmp[64];
        size_t l = 0;
        char *e;
        if (*p == '#') {
            while (p < end && *p != '\n')
                p++;
            continue;
        }
        if (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ',') {
            p++;
            continue;
        }
        while (p + l < end && l < sizeof tmp - 1 && !(p[l] == ' ' || p[l] == '\t' || p[l] == '\n' || p[l] == '\r' ||
                                                       p[l] == ',' || p[l] == '#'))
            l++;
        memcpy(tmp, p, l);
        tmp[l] = 0;
        if (count == 17)
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: more than 16 numbers", name);
        v[count] = strtod(tmp, &e);
        if (e == tmp || *e || !isfinite(v[count]) || fabs(v[count]) > 1e30)
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: number %d '%.40s' is not a finite number", name, count + 1,
                                 tmp);
        count++;
        p += l;
    }
    if (count != 12 && count != 16)
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %d numbers (a 3 x 4 or 4 x 4 matrix has 12 or 16)", name, count);
    for (i = 0; i < 12; i++)
        m[i] = v[i];
    m[12] = m[13] = m[14] = 0.0, m[15] = 1.0;
    if (count == 16 && (fabs(v[12]) > 1e-9 || fabs(v[13]) > 1e-9 || fabs(v[14]) > 1e-9 || fabs(v[15] - 1.0) > 1e-9))
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: the last row is not 0 0 0 1", name);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            S[3 * i + j] = m[4 * i + j];
    det = S[0] * (S[4] * S[8] - S[5] * S[7]) - S[1] * (S[3] * S[8] - S[5] * S[6]) + S[2] * (S[3] * S[7] - S[4] * S[6]);
    if (!(det > 0))
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: the 3 x 3 part has determinant %g: not a rotation times a "
                             "positive scale%s", name, det, det < 0 ? " (a reflection)" : "");
    scale = cbrt(det);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double d = 0.0;
            for (k = 0; k < 3; k++)
                d += S[3 * k + i] * S[3 * k + j];
            d /= scale * scale;
            if (fabs(d - (i == j ? 1.0 : 0.0)) > 1e-5)
                return ltc_error_set(err, LTC_ERR_FORMAT, "%s: the 3 x 3 part is not a rotation times a scale (its "
                                     "columns %d and %d: %g)", name, i, j, d);
        }
    return LTC_OK;
}

/* ---- the plugin: one file of a model folder, cameras only ------------------------------------------- */

static int colmap_probe(void *user, const void *head, size_t n, const char *hint)
{
    const char *base;
    (void)user;
    (void)head;
    (void)n;
    if (!hint)
        return 0;
    base = strrchr(hint, '/');
    base = base ? base + 1 : hint;
    if (strcmp(base, "cameras.txt") == 0 || strcmp(base, "images.txt") == 0 || strcmp(base, "cameras.bin") == 0 ||
        strcmp(base, "images.bin") == 0)
        return 80;
    return 0;
}

static ltc_status colmap_p_load_io(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
                                   ltc_asset *out, ltc_error *err)
{
    const char *base = io->name ? strrchr(io->name, '/') : NULL;
    int binary;
    ltc_io sub[2];
    void *data[2] = {NULL, NULL};
    size_t size[2] = {0, 0};
    static const char *const txt[2] = {"cameras.txt", "images.txt"}, *const bin_names[2] = {"cameras.bin",
                                                                                              "images.bin"};
    ltc_load_options o;
    ltc_status s = LTC_OK;
    int k;
    (void)user;
    base = base ? base + 1 : io->name ? io->name : "";
    binary = strstr(base, ".bin") != NULL;
    if (!io->open)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "colmap: a model needs its folder (io->open) for %s and %s",
                             binary ? "cameras.bin" : "cameras.txt", binary ? "images.bin" : "images.txt");
    for (k = 0; k < 2 && s == LTC_OK; k++) {
        s = io->open(io->user, binary ? bin_names[k] : txt[k], &sub[k], err);
        if (s != LTC_OK)
            break;
        s = ltc_io_read_heap_opt(&sub[k], opt, &data[k], &size[k], err);
        if (sub[k].close)
            sub[k].close(&sub[k]);
    }
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_DATASET;
    memcpy(out->format, "colmap", 7);
    memset(&o, 0, sizeof o);
    if (opt)
        o = *opt;
    o.flags |= LTC_LOAD_SKIP_FRAMES; /* the photographs are in another folder: ltc_load_dataset_path */
    if (s == LTC_OK)
        s = ltc_colmap_load_memory(data[0], size[0], data[1], size[1], binary, binary ? bin_names : txt, NULL, NULL,
                                   NULL, &o, arena, &out->dataset, NULL, err);
    free(data[0]);
    free(data[1]);
    return s;
}

static const ltc_plugin colmap_plugin = {
    LTC_PLUGIN_ABI_VERSION, "colmap", COLMAP_PLUGIN_VERSION, LTC_ASSET_DATASET, 0, NULL,
    colmap_probe, NULL, colmap_p_load_io, NULL};

const ltc_plugin *ltc_plugin_colmap(void)
{
    return &colmap_plugin;
}
