/* plugins/all/dataset.c -- ltc_load_dataset_path: a transforms JSON or a COLMAP model folder. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ltcir/plugin_colmap.h"
#include "ltcir/plugin_dataset.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_frame.h"
#include "ltcir/plugin_nerf.h"

#define DS_PATH_MAX 4096u

static int is_dir(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

static int is_file(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

static int join(char *out, size_t cap, const char *a, const char *b)
{
    size_t n = strlen(a);
    int r = snprintf(out, cap, "%s%s%s", a, n && a[n - 1] == '/' ? "" : "/", b);
    return r > 0 && (size_t)r < cap;
}

/* an io whose open serves names relative to a folder (every name checked by ltc_path_is_contained) */
typedef struct dir_io {
    char dir[DS_PATH_MAX];
    const ltc_file_watch *watch; /* NULL: nobody */
} dir_io;

static ltc_status dir_open(void *user, const char *rel, ltc_io *out, ltc_error *err)
{
    const dir_io *d = (const dir_io *)user;
    char full[2 * DS_PATH_MAX];
    if (!ltc_path_is_contained(rel))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: refusing '%s' (absolute or outside the folder)", d->dir,
                             rel ? rel : "(null)");
    if (!join(full, sizeof full, d->dir, rel))
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s/%s: path too long", d->dir, rel);
    return ltc_file_io_open_watched(full, d->watch, out, err);
}

static void dir_io_init(ltc_io *io, dir_io *d, const char *dir)
{
    snprintf(d->dir, sizeof d->dir, "%s", dir);
    d->watch = NULL;
    memset(io, 0, sizeof *io);
    io->version = LTC_PLUGIN_ABI_VERSION;
    io->user = d;
    io->name = d->dir;
    io->open = dir_open;
}

static ltc_status read_whole(const char *path, const ltc_load_options *opt, void **data, size_t *size,
                             ltc_error *err)
{
    ltc_io io;
    ltc_status s = ltc_file_io_open(path, &io, err);
    if (s != LTC_OK)
        return s;
    s = ltc_io_read_heap_opt(&io, opt, data, size, err);
    ltc_file_io_close(&io);
    return s;
}

/* the model's two files: binary first, as COLMAP prefers them */
static int model_files(const char *dir, int *binary)
{
    char a[DS_PATH_MAX], b[DS_PATH_MAX];
    if (join(a, sizeof a, dir, "cameras.bin") && join(b, sizeof b, dir, "images.bin") && is_file(a) && is_file(b)) {
        *binary = 1;
        return 1;
    }
    if (join(a, sizeof a, dir, "cameras.txt") && join(b, sizeof b, dir, "images.txt") && is_file(a) && is_file(b)) {
        *binary = 0;
        return 1;
    }
    return 0;
}

static ltc_status load_colmap(const ltc_registry *reg, const char *model, ltc_dataset_options *dopt,
                              const ltc_load_options *opt, ltc_arena *arena, ltc_dataset *out, ltc_error *err)
{
    static const char *const txt[2] = {"cameras.txt", "images.txt"}, *const bin[2] = {"cameras.bin", "images.bin"};
    char path[2][DS_PATH_MAX], images[DS_PATH_MAX] = "", masks[DS_PATH_MAX] = "";
    void *data[2] = {NULL, NULL};
    size_t size[2] = {0, 0};
    int binary = 0, k, skip = opt && (opt->flags & LTC_LOAD_SKIP_FRAMES);
    int find = !skip || (opt->flags & LTC_LOAD_RESOLVE_FRAMES); /* the image and mask folders */
    ltc_colmap_options copt;
    ltc_colmap_summary sum;
    ltc_load_options o;
    dir_io di, dm;
    ltc_io iio, mio;
    ltc_status s = LTC_OK;
    const char *names[2];
    memset(&copt, 0, sizeof copt);
    memset(&o, 0, sizeof o);
    if (opt)
        o = *opt;
    if (!o.registry)
        o.registry = reg;
    if (!model_files(model, &binary))
        return ltc_error_set(err, LTC_ERR_IO, "%s: no COLMAP model here (cameras.bin + images.bin or cameras.txt + "
                             "images.txt)", model);
    for (k = 0; k < 2; k++) {
        if (!join(path[k], sizeof path[k], model, binary ? bin[k] : txt[k]))
            return ltc_error_set(err, LTC_ERR_LIMIT, "%s: path too long", model);
        names[k] = path[k];
    }
    if (dopt) {
        copt.world_up = dopt->world_up;
        if (dopt->similarity_file) {
            void *t = NULL;
            size_t tn = 0;
            if ((s = read_whole(dopt->similarity_file, opt, &t, &tn, err)) != LTC_OK)
                return s;
            s = ltc_similarity_parse(t, tn, dopt->similarity_file, copt.similarity, err);
            free(t);
            if (s != LTC_OK)
                return s;
            copt.has_similarity = 1;
        }
    }
    if (find) {
        if (dopt && dopt->images_dir) {
            snprintf(images, sizeof images, "%s", dopt->images_dir);
            if (!is_dir(images))
                return ltc_error_set(err, LTC_ERR_IO, "%s: the image folder is not a folder", images);
        } else {
            char a[DS_PATH_MAX], b[DS_PATH_MAX];
            if (join(a, sizeof a, model, "../../images") && is_dir(a))
                snprintf(images, sizeof images, "%s", a);
            else if (join(b, sizeof b, model, "../images") && is_dir(b))
                snprintf(images, sizeof images, "%s", b);
            else
                return ltc_error_set(err, LTC_ERR_IO, "%s: no image folder where COLMAP puts it (%s or %s): give it "
                                     "(--images DIR)", model, a, b);
        }
        if (dopt && dopt->masks_dir) {
            snprintf(masks, sizeof masks, "%s", dopt->masks_dir);
            if (!is_dir(masks))
                return ltc_error_set(err, LTC_ERR_IO, "%s: the mask folder is not a folder", masks);
        } else if (join(masks, sizeof masks, images, "../masks") && !is_dir(masks)) {
            masks[0] = 0;
        }
    }
    for (k = 0; k < 2 && s == LTC_OK; k++)
        s = read_whole(path[k], opt, &data[k], &size[k], err);
    if (s == LTC_OK) {
        dir_io_init(&iio, &di, images);
        dir_io_init(&mio, &dm, masks);
        s = ltc_colmap_load_memory(data[0], size[0], data[1], size[1], binary, names, skip ? NULL : &iio,
                                   find && masks[0] ? &mio : NULL, &copt, &o, arena, out, &sum, err);
    }
    free(data[0]);
    free(data[1]);
    if (s == LTC_OK && dopt) {
        memcpy(dopt->format, "colmap", 7);
        snprintf(dopt->model_dir, sizeof dopt->model_dir, "%s", model);
        snprintf(dopt->images_found, sizeof dopt->images_found, "%s", images);
        snprintf(dopt->masks_found, sizeof dopt->masks_found, "%s", masks);
        dopt->colmap = sum;
        memcpy(dopt->applied, copt.applied, sizeof dopt->applied);
    }
    return s;
}

ltc_status ltc_load_dataset_path(const ltc_registry *reg, const char *path, ltc_dataset_options *dopt,
                                 const ltc_load_options *opt, ltc_arena *arena, ltc_dataset *out, ltc_error *err)
{
    const char *base;
    size_t n;
    int k, binary;
    if (!path || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "dataset: NULL argument");
    memset(out, 0, sizeof *out);
    n = strlen(path);
    if (n == 0 || n >= DS_PATH_MAX - 32)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "dataset: path empty or longer than %u", DS_PATH_MAX - 32);
    if (dopt) {
        memset(dopt->format, 0, sizeof dopt->format);
        dopt->model_dir[0] = dopt->images_found[0] = dopt->masks_found[0] = 0;
        memset(&dopt->colmap, 0, sizeof dopt->colmap);
        memset(dopt->applied, 0, sizeof dopt->applied);
        for (k = 0; k < 4; k++)
            dopt->applied[5 * k] = 1.0;
    }
    if (is_dir(path)) {
        char sub[DS_PATH_MAX];
        if (model_files(path, &binary))
            return load_colmap(reg, path, dopt, opt, arena, out, err);
        if (join(sub, sizeof sub, path, "sparse/0") && model_files(sub, &binary))
            return load_colmap(reg, sub, dopt, opt, arena, out, err);
        if (join(sub, sizeof sub, path, "sparse") && model_files(sub, &binary))
            return load_colmap(reg, sub, dopt, opt, arena, out, err);
        return ltc_error_set(err, LTC_ERR_IO, "%s: a folder without a COLMAP model (cameras + images .bin or .txt, "
                             "here or in sparse/0 or sparse)", path);
    }
    base = strrchr(path, '/');
    base = base ? base + 1 : path;
    if (strcmp(base, "cameras.txt") == 0 || strcmp(base, "images.txt") == 0 || strcmp(base, "cameras.bin") == 0 ||
        strcmp(base, "images.bin") == 0) {
        char dir[DS_PATH_MAX];
        size_t dn = (size_t)(base - path);
        if (dn == 0)
            snprintf(dir, sizeof dir, ".");
        else
            snprintf(dir, sizeof dir, "%.*s", (int)(dn - 1), path);
        return load_colmap(reg, dir[0] ? dir : "/", dopt, opt, arena, out, err);
    }
    {
        ltc_io io;
        void *data = NULL;
        size_t size = 0;
        ltc_load_options o;
        ltc_status s = ltc_file_io_open(path, &io, err);
        if (s != LTC_OK)
            return s;
        memset(&o, 0, sizeof o);
        if (opt)
            o = *opt;
        if (!o.registry)
            o.registry = reg;
        s = ltc_io_read_heap_opt(&io, &o, &data, &size, err);
        if (s == LTC_OK)
            s = ltc_nerf_load(data, size, &io, &o, arena, out, err);
        free(data);
        ltc_file_io_close(&io);
        if (s != LTC_OK) {
            char msg[LTC_ERROR_MESSAGE_MAX];
            if (err && !strstr(err->message, path)) {
                memcpy(msg, err->message, sizeof msg);
                s = ltc_error_set(err, s, "%s: %s", path, msg);
            }
            return s;
        }
        if (dopt)
            memcpy(dopt->format, "nerf", 5);
        return LTC_OK;
    }
}

ltc_status ltc_dataset_load_frame(const char *path, const ltc_dataset_options *dopt, const ltc_load_options *opt,
                                  const ltc_file_watch *watch, ltc_arena *arena, ltc_frame *f, ltc_error *err)
{
    char dir[DS_PATH_MAX];
    dir_io di, dm;
    ltc_io iio, mio;
    ltc_load_options o;
    ltc_status s;
    int colmap;
    if (!path || !dopt || !arena || !f || !f->resolved_path)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "dataset frame: NULL argument, or a frame not found "
                             "(LTC_LOAD_RESOLVE_FRAMES)");
    colmap = strcmp(dopt->format, "colmap") == 0;
    if (colmap) {
        snprintf(dir, sizeof dir, "%s", dopt->images_found);
    } else {
        const char *slash = strrchr(path, '/');
        if (!slash)
            snprintf(dir, sizeof dir, ".");
        else if (slash == path)
            snprintf(dir, sizeof dir, "/");
        else
            snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    }
    memset(&o, 0, sizeof o);
    if (opt)
        o = *opt;
    o.flags &= ~(uint32_t)(LTC_LOAD_SKIP_FRAMES | LTC_LOAD_RESOLVE_FRAMES | LTC_LOAD_HEADER_ONLY);
    dir_io_init(&iio, &di, dir);
    di.watch = watch;
    memset(&f->image, 0, sizeof f->image);
    memset(&f->mask, 0, sizeof f->mask);
    f->masked_count = 0;
    if ((s = ltc_frame_load_image(&iio, f->resolved_path, &o, arena, f, err)) != LTC_OK)
        return s;
    if (f->image.width != f->camera.width || f->image.height != f->camera.height)
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s/%s is %ux%u, its camera %ux%u", dir, f->resolved_path,
                             f->image.width, f->image.height, f->camera.width, f->camera.height);
    if (f->mask_path) {
        if (colmap) {
            dir_io_init(&mio, &dm, dopt->masks_found);
            dm.watch = watch;
        }
        s = ltc_frame_load_mask(colmap ? &mio : &iio, f->mask_path, &o, arena, f, err);
    } else if (o.flags & LTC_LOAD_ALPHA_MASK) {
        s = ltc_frame_mask_from_alpha(f, arena, err);
    }
    return s;
}

ltc_status ltc_mesh_apply_similarity(ltc_mesh *mesh, const double a[16], ltc_error *err)
{
    double det, scale, Q[9];
    uint32_t v;
    int i, k;
    if (!mesh || !a)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mesh transform: NULL argument");
    for (i = 0; i < 16; i++)
        if (!isfinite(a[i]))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mesh transform: element %d is not finite", i);
    det = a[0] * (a[5] * a[10] - a[6] * a[9]) - a[1] * (a[4] * a[10] - a[6] * a[8]) + a[2] * (a[4] * a[9] - a[5] * a[8]);
    if (!(det > 0))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mesh transform: determinant %g is not positive", det);
    scale = cbrt(det);
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++)
            Q[3 * i + k] = a[4 * i + k] / scale;
    for (v = 0; v < mesh->vertex_count; v++) {
        float *p = mesh->positions + 3u * v;
        double q[3];
        for (i = 0; i < 3; i++)
            q[i] = a[4 * i] * p[0] + a[4 * i + 1] * p[1] + a[4 * i + 2] * p[2] + a[4 * i + 3];
        for (i = 0; i < 3; i++)
            p[i] = (float)q[i];
        if (mesh->normals) {
            float *nr = mesh->normals + 3u * v;
            double m[3], l;
            for (i = 0; i < 3; i++)
                m[i] = Q[3 * i] * nr[0] + Q[3 * i + 1] * nr[1] + Q[3 * i + 2] * nr[2];
            l = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
            for (i = 0; i < 3; i++)
                nr[i] = l > 0 ? (float)(m[i] / l) : 0.0f;
        }
    }
    ltc_mesh_update_bounds(mesh);
    return LTC_OK;
}
