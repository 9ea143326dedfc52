/* plugins/nerf/nerf.c -- NeRF-style transforms_*.json datasets: cameras and EXR/PNG frames, arena memory. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_nerf.h"
#include "ltcir/plugin_png.h"

#define NERF_PLUGIN_VERSION 1u
#define NERF_MAX_PATH 4096u

static int get_number(const cJSON *obj, const char *key, double *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v)
        return 0;
    if (!cJSON_IsNumber(v))
        return -1;
    *out = v->valuedouble;
    return isfinite(*out) ? 1 : -1;
}

static char *arena_strdup(ltc_arena *arena, const char *s, size_t n)
{
    void *p = NULL;
    if (ltc_arena_alloc_array(arena, n + 1, 1, 1, &p) != LTC_OK)
        return NULL;
    memcpy(p, s, n);
    ((char *)p)[n] = 0;
    return (char *)p;
}

static ltc_status load_frame_image(const ltc_io *io, const char *path, const ltc_load_options *opt,
                                   ltc_arena *arena, ltc_image *img, ltc_error *err)
{
    ltc_io sub;
    ltc_status s;
    unsigned char head[8];
    size_t got = 0;
    memset(img, 0, sizeof *img);
    s = io->open(io->user, path, &sub, err);
    if (s != LTC_OK)
        return s;
    if (opt && opt->registry) {
        ltc_asset a;
        s = ltc_registry_load_io(opt->registry, &sub, opt, arena, &a, err);
        if (s == LTC_OK && a.kind != LTC_ASSET_IMAGE)
            s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: not an image", path);
        if (s == LTC_OK)
            *img = a.image;
    } else if (sub.read(sub.user, 0, head, sizeof head, &got) != LTC_OK) {
        s = ltc_error_set(err, LTC_ERR_IO, "%s: cannot read", path);
    } else if (got >= 4 && head[0] == 0x76 && head[1] == 0x2f && head[2] == 0x31 && head[3] == 0x01) {
        s = ltc_exr_load_io(&sub, opt, arena, img, err);
    } else if (got == 8 && head[0] == 0x89 && head[1] == 'P') {
        s = ltc_png_load_io(&sub, LTC_PNG_LINEARIZE, opt, arena, img, err);
    } else {
        s = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: frame is neither EXR nor PNG", path);
    }
    if (sub.close)
        sub.close(&sub);
    return s;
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

ltc_status ltc_nerf_load(const void *json, size_t size, const ltc_io *io, const ltc_load_options *opt,
                         ltc_arena *arena, ltc_dataset *out, ltc_error *err)
{
    ltc_load_limits lim;
    cJSON *root = NULL;
    const cJSON *frames, *fr;
    double angle = -1.0, w = -1.0, h = -1.0, flx = -1.0, fly = -1.0, cx = -1.0, cy = -1.0;
    int r, nframes, i, skip;
    int have_angle, have_w, have_h, have_flx, have_fly, have_cx, have_cy;
    ltc_status s = LTC_OK;
    void *p = NULL;
    uint32_t width = 0, height = 0;
    if (!json || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "nerf: NULL argument");
    memset(out, 0, sizeof *out);
    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &lim);
    skip = opt && (opt->flags & LTC_LOAD_SKIP_FRAMES);
    if ((uint64_t)size > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "nerf: %zu-byte JSON exceeds the file limit", size);
    root = cJSON_ParseWithLength((const char *)json, size);
    if (!root)
        return ltc_error_set(err, LTC_ERR_FORMAT, "nerf: JSON does not parse (near byte %ld)",
                             cJSON_GetErrorPtr() ? (long)(cJSON_GetErrorPtr() - (const char *)json) : -1L);
    if (!cJSON_IsObject(root)) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: top level is not an object");
        goto done;
    }
    /* every field, when present, must be valid: a bad value is refused by name, never taken for "absent"
     * (-1 below, which ltc_camera_intrinsics reads as absent) */
#define NUM(key, var, have)                                                                               \
    r = get_number(root, key, &var);                                                                      \
    if (r < 0) {                                                                                          \
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: '%s' is not a finite number", key);                 \
        goto done;                                                                                        \
    }                                                                                                     \
    have = r > 0;
    NUM("camera_angle_x", angle, have_angle)
    NUM("w", w, have_w)
    NUM("h", h, have_h)
    NUM("fl_x", flx, have_flx)
    NUM("fl_y", fly, have_fly)
    NUM("cx", cx, have_cx)
    NUM("cy", cy, have_cy)
#undef NUM
    if (have_w && !(w >= 1 && w <= lim.max_image_width && w == floor(w))) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: 'w' is %g, not an image width (a whole number in 1..%u)", w,
                          lim.max_image_width);
        goto done;
    }
    if (have_h && !(h >= 1 && h <= lim.max_image_height && h == floor(h))) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: 'h' is %g, not an image height (a whole number in 1..%u)",
                          h, lim.max_image_height);
        goto done;
    }
    if (have_w != have_h) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: '%s' is given without '%s'", have_w ? "w" : "h",
                          have_w ? "h" : "w");
        goto done;
    }
    {
        static const char *const keys[4] = {"fl_x", "fl_y", "cx", "cy"};
        const double vals[4] = {flx, fly, cx, cy};
        const int have[4] = {have_flx, have_fly, have_cx, have_cy};
        for (i = 0; i < 4; i++)
            if (have[i] && !(vals[i] > 0 && vals[i] <= 1e30)) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: '%s' is %g, not a positive number of pixels", keys[i],
                                  vals[i]);
                goto done;
            }
    }
    if (have_angle && !(angle > 0 && angle < 3.14159)) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: 'camera_angle_x' is %g, outside (0, pi)", angle);
        goto done;
    }
    if (!have_angle && !have_flx) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: no camera_angle_x and no fl_x");
        goto done;
    }
    frames = cJSON_GetObjectItemCaseSensitive(root, "frames");
    if (!cJSON_IsArray(frames)) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: 'frames' missing or not an array");
        goto done;
    }
    nframes = cJSON_GetArraySize(frames);
    if (nframes < 1 || (uint32_t)nframes > lim.max_frames) {
        s = ltc_error_set(nframes < 1 ? err : err, nframes < 1 ? LTC_ERR_FORMAT : LTC_ERR_LIMIT,
                          "nerf: %d frames (1..%u)", nframes, lim.max_frames);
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
    if (w > 0)
        width = (uint32_t)w;
    if (h > 0)
        height = (uint32_t)h;
    i = 0;
    cJSON_ArrayForEach(fr, frames) {
        ltc_frame *f = &out->frames[i];
        const cJSON *fp = cJSON_GetObjectItemCaseSensitive(fr, "file_path");
        const cJSON *tm = cJSON_GetObjectItemCaseSensitive(fr, "transform_matrix");
        const cJSON *row;
        int ri = 0;
        size_t n;
        if (!cJSON_IsObject(fr) || !cJSON_IsString(fp) || !fp->valuestring) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d has no file_path string", i);
            goto done;
        }
        n = strlen(fp->valuestring);
        if (n == 0 || n > NERF_MAX_PATH) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d file_path empty or longer than %u", i,
                              NERF_MAX_PATH);
            goto done;
        }
        f->file_path = arena_strdup(arena, fp->valuestring, n);
        if (!f->file_path) {
            s = ltc_error_set(err, LTC_ERR_NOMEM, "nerf: frame %d path does not fit the arena", i);
            goto done;
        }
        if (!cJSON_IsArray(tm) || cJSON_GetArraySize(tm) != 4) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix is not 4 rows", i);
            goto done;
        }
        cJSON_ArrayForEach(row, tm) {
            const cJSON *v;
            int ci = 0;
            if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != 4) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix row %d is not 4 numbers",
                                  i, ri);
                goto done;
            }
            cJSON_ArrayForEach(v, row) {
                if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble) || fabs(v->valuedouble) > 1e30) {
                    s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d transform_matrix[%d][%d] is not a "
                                      "finite number", i, ri, ci);
                    goto done;
                }
                f->camera.c2w[4 * ri + ci] = (float)v->valuedouble;
                ci++;
            }
            ri++;
        }
        if (!skip) {
            s = resolve_frame(io, arena, f->file_path, &f->resolved_path, err);
            if (s == LTC_OK)
                s = load_frame_image(io, f->resolved_path, opt, arena, &f->image, err);
            if (s != LTC_OK)
                goto done;
            if (!width) {
                width = f->image.width;
                height = f->image.height;
            }
            if (f->image.width != width || f->image.height != height) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: frame %d (%s) is %ux%u, expected %ux%u", i,
                                  f->resolved_path, f->image.width, f->image.height, width, height);
                goto done;
            }
        } else if (!width || !height) {
            ltc_load_options o;
            memset(&o, 0, sizeof o);
            if (opt)
                o = *opt;
            o.flags |= LTC_LOAD_HEADER_ONLY;
            o.registry = NULL;
            if (!io || !io->open) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "nerf: w / h absent and no file access to read a frame");
                goto done;
            }
            s = resolve_frame(io, arena, f->file_path, &f->resolved_path, err);
            if (s == LTC_OK)
                s = load_frame_image(io, f->resolved_path, &o, arena, &f->image, err);
            if (s != LTC_OK)
                goto done;
            width = f->image.width;
            height = f->image.height;
            memset(&f->image, 0, sizeof f->image);
        }
        i++;
    }
    for (i = 0; i < nframes; i++) {
        ltc_frame *f = &out->frames[i];
        float c2w[16];
        memcpy(c2w, f->camera.c2w, sizeof c2w);
        s = ltc_camera_intrinsics(&f->camera, width, height, (float)angle, (float)flx, (float)fly, (float)cx,
                                  (float)cy, err);
        memcpy(f->camera.c2w, c2w, sizeof c2w);
        if (s == LTC_OK)
            s = ltc_camera_validate(&f->camera, err);
        if (s != LTC_OK) {
            char msg[LTC_ERROR_MESSAGE_MAX];
            memcpy(msg, err ? err->message : "", err ? sizeof msg : 1);
            s = ltc_error_set(err, s, "nerf: frame %d: %s", i, err ? msg : "invalid camera");
            goto done;
        }
    }
    out->frame_count = (uint32_t)nframes;
    out->width = width;
    out->height = height;
    out->camera_angle_x = out->frames[0].camera.camera_angle_x;
done:
    cJSON_Delete(root);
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
