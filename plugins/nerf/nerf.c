/* plugins/nerf/nerf.c -- NeRF-style transforms_*.json datasets: cameras (per-dataset or per-frame intrinsics
 * and lens distortion), frames (EXR, PNG, JPEG) and masks, arena memory. The JSON is walked by json_scan.h,
 * which keeps nothing but what is read here: the memory is the frames', whatever else the file holds. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "json_scan.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_frame.h"
#include "ltcir/plugin_nerf.h"

#define NERF_PLUGIN_VERSION 1u
#define NERF_MAX_PATH 4096u

static char *arena_strdup(ltc_arena *arena, const char *s, size_t n)
{
    void *p = NULL;
    if (ltc_arena_alloc_array(arena, n + 1, 1, 1, &p) != LTC_OK)
        return NULL;
    memcpy(p, s, n);
    ((char *)p)[n] = 0;
    return (char *)p;
}

/* The frame's file: path without "./", with ".png" / ".exr" appended when it has no extension and the
 * plain name does not open. Returns the resolved name in *resolved (arena). */
static ltc_status resolve_frame(const ltc_io *io, ltc_arena *arena, const char *path, char **resolved,
                                ltc_error *err)
{
    static const char *const exts[] = {"", ".png", ".exr"};
    const char *p = path;
    const char *slash, *dot;
    size_t n, i;
    char buf[NERF_MAX_PATH + 8];
    ltc_error first;
    ltc_error_clear(&first);
    while (p[0] == '.' && p[1] == '/')
        p += 2;
    n = strlen(p);
    if (n == 0 || n > NERF_MAX_PATH)
        return ltc_error_set(err, LTC_ERR_FORMAT, "frame path '%s' is empty or too long", path);
    if (!ltc_path_is_contained(p))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "frame path '%s' is absolute or leaves the dataset "
                             "folder", path);
    slash = strrchr(p, '/');
    dot = strrchr(p, '.');
    for (i = 0; i < 3; i++) {
        ltc_io sub;
        ltc_error e;
        size_t el = strlen(exts[i]);
        if (i > 0 && dot && (!slash || dot > slash))
            break; /* has an extension: only the plain name */
        memcpy(buf, p, n);
        memcpy(buf + n, exts[i], el + 1);
        ltc_error_clear(&e);
        if (io->open(io->user, buf, &sub, &e) != LTC_OK) {
            if (i == 0)
                first = e; /* why the name as given does not open (missing, not a regular file, ...) */
        } else {
            if (sub.close)
                sub.close(&sub);
            *resolved = arena_strdup(arena, buf, n + el);
            if (!*resolved)
                return ltc_error_set(err, LTC_ERR_NOMEM, "frame path does not fit the arena");
            return LTC_OK;
        }
    }
    if (dot && (!slash || dot > slash)) /* only the name was tried: its own reason, which names it */
        return ltc_error_set(err, first.status ? first.status : LTC_ERR_IO, "%s",
                             first.message[0] ? first.message : "frame not found");
    return ltc_error_set(err, LTC_ERR_IO, "frame '%s' not found (tried the name, .png and .exr)", path);
}

/* ---- intrinsics, at the top level or in a frame -------------------------------------------------------- */

enum { I_ANGLE, I_W, I_H, I_FLX, I_FLY, I_CX, I_CY, I_K1, I_K2, I_P1, I_P2, I_K3, I_K4, I_COUNT };
static const char *const intr_keys[I_COUNT] = {"camera_angle_x", "w", "h", "fl_x", "fl_y", "cx", "cy",
                                               "k1", "k2", "p1", "p2", "k3", "k4"};

typedef struct nerf_intr {
    double v[I_COUNT];
    uint32_t have;        /* 1 << I_* */
    uint32_t have_model;  /* camera_model given */
} nerf_intr;

/* 1 when `key` is an intrinsics key (its value read into *in), 0 when it is not, -1 (err set) on a bad value.
 * `where` is "" or "frame N " for messages. */
static int intr_member(js *j, const char *key, size_t key_len, nerf_intr *in, const char *where,
                       const ltc_load_limits *lim, ltc_status *st, ltc_error *err)
{
    int i;
    if (key_len < JS_KEY_MAX && strcmp(key, "camera_model") == 0) {
        static const char *const ok[] = {"PINHOLE", "SIMPLE_PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV"};
        char model[40];
        size_t n = 0, m;
        if (in->have_model) {
            *st = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: %s'camera_model' appears twice", where);
            return -1;
        }
        if (js_kind(j) != '"') {
            *st = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: %s'camera_model' is not a string", where);
            return -1;
        }
        if ((*st = js_string(j, model, sizeof model, &n)) != LTC_OK)
            return -1;
        for (m = 0; m < sizeof ok / sizeof ok[0]; m++)
            if (n < sizeof model && strcmp(model, ok[m]) == 0)
                break;
        if (m == sizeof ok / sizeof ok[0]) {
            *st = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "nerf: %s'camera_model' %s%s is not supported (PINHOLE, "
                                "SIMPLE_PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)", where, model,
                                n < sizeof model ? "" : "...");
            return -1;
        }
        in->have_model = 1;
        return 1;
    }
    for (i = 0; i < I_COUNT; i++)
        if (key_len < JS_KEY_MAX && strcmp(key, intr_keys[i]) == 0)
            break;
    if (i == I_COUNT)
        return 0;
    if (in->have & (1u << i)) {
        *st = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: %s'%s' appears twice", where, intr_keys[i]);
        return -1;
    }
    if (js_kind(j) != 'n') {
        *st = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: %s'%s' is not a finite number", where, intr_keys[i]);
        return -1;
    }
    if ((*st = js_number(j, &in->v[i])) != LTC_OK)
        return -1;
    if (!isfinite(in->v[i])) {
        *st = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: %s'%s' is not a finite number", where, intr_keys[i]);
        return -1;
    }
    in->have |= 1u << i;
    {
        double v = in->v[i];
        const char *bad = NULL;
        if ((i == I_W || i == I_H) &&
            !(v >= 1 && v <= (i == I_W ? lim->max_image_width : lim->max_image_height) && v == floor(v)))
            bad = i == I_W ? "not an image width (a whole number in 1..%u)" : "not an image height (a whole number "
                                                                               "in 1..%u)";
        else if (i >= I_FLX && i <= I_CY && !(v > 0 && v <= 1e30))
            bad = "not a positive number of pixels";
        else if (i == I_ANGLE && !(v > 0 && v < 3.14159))
            bad = "outside (0, pi)";
        else if (i >= I_K1 && i <= I_P2 && !(fabs(v) <= 1e4))
            bad = "not a distortion coefficient within +-1e4";
        else if ((i == I_K3 || i == I_K4) && v != 0.0)
            bad = "not 0: only k1, k2, p1, p2 are modelled (OPENCV)";
        if (bad) {
            char how[96];
            snprintf(how, sizeof how, bad, i == I_W ? lim->max_image_width : lim->max_image_height);
            *st = ltc_error_set(err, (i == I_K3 || i == I_K4) ? LTC_ERR_UNSUPPORTED : LTC_ERR_FORMAT,
                                "nerf: %s'%s' is %g, %s", where, intr_keys[i], v, how);
            return -1;
        }
    }
    return 1;
}

static ltc_status intr_check(const nerf_intr *in, const char *where, ltc_error *err)
{
    int hw = (in->have >> I_W) & 1, hh = (in->have >> I_H) & 1;
    if (hw != hh)
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: %s'%s' is given without '%s'", where, hw ? "w" : "h",
                             hw ? "h" : "w");
    return LTC_OK;
}

/* ---- the frames --------------------------------------------------------------------------------------- */

typedef struct nerf_frame_text {
    nerf_intr intr;
    const char *mask; /* in the JSON text, decoded into the arena when the frame is loaded */
} nerf_frame_text;

static ltc_status read_string_member(js *j, ltc_arena *arena, const char *what, int frame, char **out,
                                     ltc_error *err)
{
    size_t n = 0;
    js save = *j;
    void *p = NULL;
    ltc_status s;
    if (js_kind(j) != '"')
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d %s is not a string", frame, what);
    if ((s = js_string(j, NULL, 0, &n)) != LTC_OK)
        return s;
    if (n == 0 || n > NERF_MAX_PATH)
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d %s empty or longer than %u", frame, what,
                             NERF_MAX_PATH);
    if (ltc_arena_alloc_array(arena, n + 1, 1, 1, &p) != LTC_OK)
        return ltc_error_set(err, LTC_ERR_NOMEM, "nerf: frame %d %s does not fit the arena", frame, what);
    *j = save;
    if ((s = js_string(j, (char *)p, n + 1, &n)) != LTC_OK)
        return s;
    if (strlen((char *)p) != n)
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d %s holds a NUL", frame, what);
    *out = (char *)p;
    return LTC_OK;
}

static ltc_status read_matrix(js *j, int frame, float c2w[16], ltc_error *err)
{
    int first, more, ri = 0;
    ltc_status s;
    if (js_kind(j) != '[')
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix is not 4 rows", frame);
    if ((s = js_array_begin(j, &first)) != LTC_OK)
        return s;
    for (;;) {
        int f2, m2, ci = 0;
        if ((s = js_array_next(j, &first, &more)) != LTC_OK)
            return s;
        if (!more)
            break;
        if (ri >= 4 || js_kind(j) != '[')
            return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix is not 4 rows", frame);
        if ((s = js_array_begin(j, &f2)) != LTC_OK)
            return s;
        for (;;) {
            double v;
            if ((s = js_array_next(j, &f2, &m2)) != LTC_OK)
                return s;
            if (!m2)
                break;
            if (ci >= 4 || js_kind(j) != 'n')
                return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix row %d is not 4 numbers",
                                     frame, ri);
            if ((s = js_number(j, &v)) != LTC_OK)
                return s;
            if (!isfinite(v) || fabs(v) > 1e30)
                return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix[%d][%d] is not a finite "
                                     "number", frame, ri, ci);
            c2w[4 * ri + ci] = (float)v;
            ci++;
        }
        if (ci != 4)
            return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix row %d is not 4 numbers",
                                 frame, ri);
        ri++;
    }
    if (ri != 4)
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix is not 4 rows", frame);
    return LTC_OK;
}

/* One frame object: file_path, transform_matrix, mask_path and intrinsics into f and *t; the rest skipped. */
static ltc_status read_frame(js *j, int i, const ltc_load_limits *lim, ltc_arena *arena, ltc_frame *f,
                             nerf_frame_text *t, ltc_error *err)
{
    int first, more, have_path = 0, have_tm = 0, have_mask = 0;
    char key[JS_KEY_MAX], where[32];
    size_t kl;
    ltc_status s;
    snprintf(where, sizeof where, "frame %d ", i);
    if (js_kind(j) != '{')
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d has no file_path string", i);
    if ((s = js_object_begin(j, &first)) != LTC_OK)
        return s;
    for (;;) {
        int r;
        if ((s = js_object_next(j, &first, key, &kl, &more)) != LTC_OK)
            return s;
        if (!more)
            break;
        if (kl < JS_KEY_MAX && strcmp(key, "file_path") == 0) {
            if (have_path++)
                return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d 'file_path' appears twice", i);
            if (js_kind(j) != '"')
                return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d has no file_path string", i);
            if ((s = read_string_member(j, arena, "file_path", i, &f->file_path, err)) != LTC_OK)
                return s;
        } else if (kl < JS_KEY_MAX && strcmp(key, "transform_matrix") == 0) {
            if (have_tm++)
                return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d 'transform_matrix' appears twice", i);
            if ((s = read_matrix(j, i, f->camera.c2w, err)) != LTC_OK)
                return s;
        } else if (kl < JS_KEY_MAX && strcmp(key, "mask_path") == 0) {
            if (have_mask++)
                return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d 'mask_path' appears twice", i);
            if ((s = read_string_member(j, arena, "mask_path", i, &f->mask_path, err)) != LTC_OK)
                return s;
        } else if ((r = intr_member(j, key, kl, &t->intr, where, lim, &s, err)) != 0) {
            if (r < 0)
                return s;
        } else if ((s = js_skip(j, 3)) != LTC_OK) {
            return s;
        }
    }
    if (!have_path)
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d has no file_path string", i);
    if (!have_tm)
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix is not 4 rows", i);
    return intr_check(&t->intr, where, err);
}

/* the value of intrinsic k for a frame: its own, else the dataset's, else -1 (absent) */
static double intr_get(const nerf_intr *frame, const nerf_intr *top, int k)
{
    if (frame->have & (1u << k))
        return frame->v[k];
    if (top->have & (1u << k))
        return top->v[k];
    return -1.0;
}

/* the frame's mask name: contained in the folder, exactly as written (a leading "./" dropped) */
static ltc_status check_mask_path(int i, char **path, ltc_error *err)
{
    char *p = *path;
    while (p[0] == '.' && p[1] == '/')
        p += 2;
    if (!ltc_path_is_contained(p))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "nerf: frame %d mask_path '%s' is absolute or leaves the "
                             "dataset folder", i, *path);
    *path = p;
    return LTC_OK;
}

ltc_status ltc_nerf_load(const void *json, size_t size, const ltc_io *io, const ltc_load_options *opt,
                         ltc_arena *arena, ltc_dataset *out, ltc_error *err)
{
    ltc_load_limits lim;
    js j;
    nerf_intr top;
    nerf_frame_text *ft = NULL;
    const char *frames_at = NULL;
    int first, more, skip, alpha_mask, nframes = 0, i, have_frames = 0;
    char key[JS_KEY_MAX];
    size_t kl;
    ltc_status s = LTC_OK;
    void *p = NULL;
    uint32_t width = 0, height = 0;
    int same_size = 1;
    if (!json || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "nerf: NULL argument");
    memset(out, 0, sizeof *out);
    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &lim);
    skip = opt && (opt->flags & LTC_LOAD_SKIP_FRAMES);
    alpha_mask = opt && (opt->flags & LTC_LOAD_ALPHA_MASK);
    if ((uint64_t)size > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "nerf: %zu-byte JSON exceeds the file limit", size);
    memset(&top, 0, sizeof top);
    j.begin = j.p = (const char *)json;
    j.end = j.begin + size;
    j.err = err;
    j.what = "nerf";
    /* pass 1: the top level; every member not ours is skipped (validated, nothing kept), the frames counted */
    if (js_kind(&j) != '{') {
        if (js_peek(&j) < 0 || js_kind(&j) == 0)
            return js_fail(&j, "does not parse");
        if ((s = js_skip(&j, 0)) != LTC_OK)
            return s;
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: top level is not an object");
    }
    if ((s = js_object_begin(&j, &first)) != LTC_OK)
        return s;
    for (;;) {
        int r;
        if ((s = js_object_next(&j, &first, key, &kl, &more)) != LTC_OK)
            goto done;
        if (!more)
            break;
        if (kl < JS_KEY_MAX && strcmp(key, "frames") == 0) {
            int f1, m1;
            if (have_frames++) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: 'frames' appears twice");
                goto done;
            }
            if (js_kind(&j) != '[') {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: 'frames' missing or not an array");
                goto done;
            }
            frames_at = j.p;
            if ((s = js_array_begin(&j, &f1)) != LTC_OK)
                goto done;
            for (;;) {
                if ((s = js_array_next(&j, &f1, &m1)) != LTC_OK)
                    goto done;
                if (!m1)
                    break;
                if ((s = js_skip(&j, 2)) != LTC_OK)
                    goto done;
                nframes++;
            }
        } else if ((r = intr_member(&j, key, kl, &top, "", &lim, &s, err)) != 0) {
            if (r < 0)
                goto done;
        } else if ((s = js_skip(&j, 1)) != LTC_OK) {
            goto done;
        }
    }
    if (js_peek(&j) >= 0) {
        s = js_fail(&j, "has content after the top-level object");
        goto done;
    }
    if ((s = intr_check(&top, "", err)) != LTC_OK)
        goto done;
    if (!have_frames) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: 'frames' missing or not an array");
        goto done;
    }
    if (nframes < 1 || (uint32_t)nframes > lim.max_frames) {
        s = ltc_error_set(err, nframes < 1 ? LTC_ERR_FORMAT : LTC_ERR_LIMIT, "nerf: %d frames (1..%u)", nframes,
                          lim.max_frames);
        goto done;
    }
    if (!skip && (!io || !io->open)) {
        s = ltc_error_set(err, LTC_ERR_INVALID_ARG, "nerf: loading frames needs file access (io->open)");
        goto done;
    }
    s = ltc_arena_calloc(arena, (size_t)nframes, sizeof(ltc_frame), 0, &p);
    if (s != LTC_OK) {
        s = ltc_error_set(err, s, "nerf: %d frames do not fit the arena", nframes);
        goto done;
    }
    out->frames = (ltc_frame *)p;
    ft = (nerf_frame_text *)calloc((size_t)nframes, sizeof *ft);
    if (!ft) {
        s = ltc_error_set(err, LTC_ERR_NOMEM, "nerf: out of heap memory for %d frames", nframes);
        goto done;
    }
    /* pass 2: the frames */
    j.p = frames_at;
    if ((s = js_array_begin(&j, &first)) != LTC_OK)
        goto done;
    for (i = 0; i < nframes; i++) {
        if ((s = js_array_next(&j, &first, &more)) != LTC_OK)
            goto done;
        if ((s = read_frame(&j, i, &lim, arena, &out->frames[i], &ft[i], err)) != LTC_OK)
            goto done;
    }
    /* the cameras, the frames' images and masks */
    for (i = 0; i < nframes; i++) {
        ltc_frame *f = &out->frames[i];
        const nerf_intr *fi = &ft[i].intr;
        double w = intr_get(fi, &top, I_W), h = intr_get(fi, &top, I_H), angle = intr_get(fi, &top, I_ANGLE);
        double flx = intr_get(fi, &top, I_FLX);
        uint32_t fw = w > 0 ? (uint32_t)w : 0, fh = h > 0 ? (uint32_t)h : 0;
        float c2w[16];
        int k;
        if (!(angle > 0) && !(flx > 0)) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: no camera_angle_x and no fl_x (frame %d)", i);
            goto done;
        }
        if (skip && (opt->flags & LTC_LOAD_RESOLVE_FRAMES) && fw) { /* found, not read */
            if (!io || !io->open) {
                s = ltc_error_set(err, LTC_ERR_INVALID_ARG, "nerf: finding frames needs file access (io->open)");
                goto done;
            }
            if ((s = resolve_frame(io, arena, f->file_path, &f->resolved_path, err)) != LTC_OK)
                goto done;
        }
        if (!skip || !fw) {
            ltc_load_options o;
            memset(&o, 0, sizeof o);
            if (opt)
                o = *opt;
            if (skip)
                o.flags |= LTC_LOAD_HEADER_ONLY;
            if (!io || !io->open) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: w / h absent and no file access to read a frame");
                goto done;
            }
            s = resolve_frame(io, arena, f->file_path, &f->resolved_path, err);
            if (s == LTC_OK)
                s = ltc_frame_load_image(io, f->resolved_path, &o, arena, f, err);
            if (s != LTC_OK)
                goto done;
            if (fw && (f->image.width != fw || f->image.height != fh)) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d (%s) is %ux%u, expected %ux%u", i,
                                  f->resolved_path, f->image.width, f->image.height, fw, fh);
                goto done;
            }
            fw = f->image.width;
            fh = f->image.height;
            if (skip)
                memset(&f->image, 0, sizeof f->image);
        }
        memcpy(c2w, f->camera.c2w, sizeof c2w);
        s = ltc_camera_intrinsics(&f->camera, fw, fh, (float)angle, (float)flx, (float)intr_get(fi, &top, I_FLY),
                                  (float)intr_get(fi, &top, I_CX), (float)intr_get(fi, &top, I_CY), err);
        memcpy(f->camera.c2w, c2w, sizeof c2w);
        for (k = 0; k < 4; k++) {
            double d = intr_get(fi, &top, I_K1 + k);
            f->camera.distortion[k] = (fi->have | top.have) & (1u << (I_K1 + k)) ? (float)d : 0.0f;
        }
        if (s == LTC_OK)
            s = ltc_camera_validate(&f->camera, err);
        if (s != LTC_OK) {
            char msg[LTC_ERROR_MESSAGE_MAX];
            memcpy(msg, err ? err->message : "", err ? sizeof msg : 1);
            s = ltc_error_set(err, s, "nerf: frame %d: %s", i, err ? msg : "invalid camera");
            goto done;
        }
        if (!skip && f->mask_path) {
            char *mp = f->mask_path;
            if ((s = check_mask_path(i, &mp, err)) != LTC_OK ||
                (s = ltc_frame_load_mask(io, mp, opt, arena, f, err)) != LTC_OK)
                goto done;
        } else if (!skip && alpha_mask) {
            if ((s = ltc_frame_mask_from_alpha(f, arena, err)) != LTC_OK)
                goto done;
        } else if (skip && f->mask_path && (opt->flags & LTC_LOAD_RESOLVE_FRAMES)) {
            if ((s = check_mask_path(i, &f->mask_path, err)) != LTC_OK) /* kept, relative to the folder */
                goto done;
        } else if (skip) {
            f->mask_path = NULL;
        }
        if (i == 0) {
            width = fw;
            height = fh;
        } else if (fw != width || fh != height) {
            same_size = 0;
        }
    }
    out->frame_count = (uint32_t)nframes;
    out->width = same_size ? width : 0;
    out->height = same_size ? height : 0;
    out->camera_angle_x = out->frames[0].camera.camera_angle_x;
done:
    free(ft);
    if (s != LTC_OK)
        memset(out, 0, sizeof *out);
    return s;
}

static int nerf_probe(void *user, const void *head, size_t n, const char *hint)
{
    const char *h = (const char *)head;
    size_t i;
    (void)user;
    if (hint) {
        const char *base = strrchr(hint, '/');
        size_t l = strlen(hint);
        base = base ? base + 1 : hint;
        if (strncmp(base, "transforms", 10) == 0 && l >= 5 && strcmp(hint + l - 5, ".json") == 0)
            return 90;
        if (l >= 5 && strcmp(hint + l - 5, ".json") == 0)
            return 30;
    }
    for (i = 0; i < n; i++) {
        if (h[i] == ' ' || h[i] == '\n' || h[i] == '\r' || h[i] == '\t')
            continue;
        return h[i] == '{' ? 3 : 0;
    }
    return 0;
}

static ltc_status nerf_p_load_memory(void *user, const void *data, size_t size, const ltc_load_options *opt,
                                     ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_DATASET;
    memcpy(out->format, "nerf", 5);
    return ltc_nerf_load(data, size, NULL, opt, arena, &out->dataset, err);
}

static ltc_status nerf_p_load_io(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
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
    out->kind = LTC_ASSET_DATASET;
    memcpy(out->format, "nerf", 5);
    s = ltc_nerf_load(data, size, io, opt, arena, &out->dataset, err);
    free(data);
    return s;
}

static const ltc_plugin nerf_plugin = {
    LTC_PLUGIN_ABI_VERSION, "nerf", NERF_PLUGIN_VERSION, LTC_ASSET_DATASET, 0, NULL,
    nerf_probe, nerf_p_load_memory, nerf_p_load_io, NULL};

const ltc_plugin *ltc_plugin_nerf(void)
{
    return &nerf_plugin;
}
