/* tools/common/tool_dataset.c -- a dataset path as the commands take it (tool_dataset.h). */
#include "tool_dataset.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ltcir/plugin_file.h"

#define PATH_BYTES 4096

void tool_dataset_args_init(tool_dataset_args *a)
{
    memset(a, 0, sizeof *a);
    a->world_up = "z";
}

static int world_up_of(const char *s, uint32_t *out)
{
    if (!strcmp(s, "z"))
        *out = LTC_WORLD_UP_Z;
    else if (!strcmp(s, "y"))
        *out = LTC_WORLD_UP_Y;
    else if (!strcmp(s, "-y"))
        *out = LTC_WORLD_UP_NEG_Y;
    else if (!strcmp(s, "auto"))
        *out = LTC_WORLD_UP_AUTO;
    else
        return 1;
    return 0;
}

int tool_dataset_args_check(const tool_cmd *c, const tool_dataset_args *a)
{
    uint32_t up;
    if (world_up_of(a->world_up, &up))
        return tool_usage_error(c, "--world-up %s: expected z, y, -y or auto", a->world_up);
    return 0;
}

/* dir/rel registered as an input (where it exists) */
static void input_at(tool_outputs *o, const char *dir, const char *rel)
{
    char p[2 * PATH_BYTES];
    if (dir && rel && snprintf(p, sizeof p, "%s/%s", dir[0] ? dir : ".", rel) < (int)sizeof p)
        tool_outputs_input(o, p);
}

/* the folder of a file's path ("." for a bare name) */
static void folder_of(const char *path, char *dir, size_t n)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, n, ".");
    else if (slash == path)
        snprintf(dir, n, "/");
    else
        snprintf(dir, n, "%.*s", (int)(slash - path), path);
}

int tool_dataset_load(tool_dataset *d, tool_outputs *outs, const ltc_registry *reg, const char *prog, const char *path,
                      const tool_dataset_args *a, int frames, ltc_arena *arena)
{
    static const char *const model[4] = {"cameras.bin", "images.bin", "cameras.txt", "images.txt"};
    char dir[PATH_BYTES];
    ltc_error err;
    uint32_t f;
    int k, colmap;
    memset(d, 0, sizeof *d);
    d->path = path;
    d->outs = outs;
    ltc_error_clear(&err);
    d->lo.version = LTC_PLUGIN_ABI_VERSION;
    d->lo.registry = reg;
    d->lo.flags = LTC_LOAD_SKIP_FRAMES | (frames ? LTC_LOAD_RESOLVE_FRAMES : 0u) | (a->alpha_mask ? LTC_LOAD_ALPHA_MASK : 0u);
    d->dopt.images_dir = a->images_dir;
    d->dopt.masks_dir = a->masks_dir;
    d->dopt.similarity_file = a->similarity;
    if (world_up_of(a->world_up ? a->world_up : "z", &d->dopt.world_up)) {
        fprintf(stderr, "%s: --world-up %s: expected z, y, -y or auto\n", prog, tool_esc(a->world_up));
        return 1;
    }
    tool_outputs_input(outs, path); /* whatever happens to its loading */
    if (a->similarity)
        tool_outputs_input(outs, a->similarity);
    if (ltc_load_dataset_path(reg, path, &d->dopt, &d->lo, arena, &d->ds, &err) != LTC_OK) {
        if (frames == 2)
            return 1; /* the frames are not there: quietly */
        if (strstr(err.message, path))
            fprintf(stderr, "%s: %s\n", prog, tool_esc(err.message));
        else
            fprintf(stderr, "%s: %s: %s\n", prog, tool_esc(path), tool_esc(err.message));
        return 1;
    }
    if (d->ds.frame_count == 0) {
        fprintf(stderr, "%s: %s: no frames\n", prog, tool_esc(path));
        return 1;
    }
    colmap = strcmp(d->dopt.format, "colmap") == 0;
    if (colmap)
        for (k = 0; k < 4; k++)
            input_at(outs, d->dopt.model_dir, model[k]);
    d->found = frames != 0;
    if (!frames) { /* the frames as they would be found, where they exist */
        if (!colmap)
            tool_outputs_dataset_frames(outs, path, &d->ds);
        return 0;
    }
    if (colmap)
        snprintf(dir, sizeof dir, "%s", d->dopt.images_found);
    else
        folder_of(path, dir, sizeof dir);
    for (f = 0; f < d->ds.frame_count; f++) {
        const ltc_frame *fr = &d->ds.frames[f];
        input_at(outs, dir, fr->resolved_path);
        if (fr->mask_path)
            input_at(outs, colmap ? d->dopt.masks_found : dir, fr->mask_path);
    }
    return 0;
}

/* the file a frame's image is read from */
static void frame_file(const tool_dataset *d, const ltc_frame *fr, char *p, size_t n)
{
    char dir[PATH_BYTES];
    if (strcmp(d->dopt.format, "colmap") == 0)
        snprintf(dir, sizeof dir, "%s", d->dopt.images_found);
    else
        folder_of(d->path, dir, sizeof dir);
    snprintf(p, n, "%s/%s", dir, fr->resolved_path ? fr->resolved_path : "");
}

/* an arena over the whole of a tool arena's block, from its (aligned) start: every frame read from the same place */
static void block_arena(const tool_arena *t, ltc_arena *a)
{
    *a = t->arena;
    ltc_arena_reset(a);
}

static ltc_status read_into(tool_dataset *d, uint32_t f, ltc_arena *arena, ltc_frame *out, ltc_error *err)
{
    ltc_status st;
    char msg[LTC_ERROR_MESSAGE_MAX];
    ltc_error_clear(err);
    *out = d->ds.frames[f];
    if ((st = ltc_dataset_load_frame(d->path, &d->dopt, &d->lo, &d->outs->watch, arena, out, err)) != LTC_OK) {
        snprintf(msg, sizeof msg, "%s", err ? err->message : "");
        ltc_error_set(err, st, "frame %u (%s): %s", (unsigned)f, tool_esc(d->ds.frames[f].file_path), msg);
        if (err && ltc_arena_needed(arena) > ltc_arena_used(arena) + ltc_arena_remaining(arena))
            snprintf(err->message + strlen(err->message), sizeof err->message - strlen(err->message),
                     " (it needs more than the %zu bytes the largest frame took when measured)",
                     ltc_arena_used(arena) + ltc_arena_remaining(arena));
    }
    return st;
}

int tool_dataset_measure(tool_dataset *d, const char *prog, ltc_alpha_census *census)
{
    tool_arena probe;
    ltc_arena pa;
    uint32_t f;
    size_t bytes = 0;
    if (!d->found) {
        fprintf(stderr, "%s: %s: the frames were not looked for (internal)\n", prog, tool_esc(d->path));
        return 1;
    }
    for (f = 0; f < d->ds.frame_count; f++) { /* room for the largest frame's image, mask and decoding scratch */
        const ltc_camera *c = &d->ds.frames[f].camera;
        size_t b = 2u * ltc_image_bytes(c->width, c->height, 4) + 8u * (size_t)c->width * c->height + ((size_t)64 << 20);
        bytes = b > bytes ? b : bytes;
    }
    if (tool_arena_init(&probe, bytes + LTC_ARENA_BASE_ALIGN)) /* touched only as far as a frame needs */
        return 1;
    block_arena(&probe, &pa);
    d->frame_peak = 0;
    d->largest_file = 0;
    for (f = 0; f < d->ds.frame_count; f++) {
        ltc_frame fr;
        char p[2 * PATH_BYTES];
        struct stat st;
        ltc_error err;
        ltc_arena_reset(&pa);
        if (read_into(d, f, &pa, &fr, &err) != LTC_OK) {
            fprintf(stderr, "%s: %s\n", prog, err.message);
            tool_arena_free(&probe);
            return 1;
        }
        if (ltc_arena_high_water(&pa) > d->frame_peak)
            d->frame_peak = ltc_arena_high_water(&pa);
        frame_file(d, &d->ds.frames[f], p, sizeof p);
        if (stat(p, &st) == 0 && (size_t)st.st_size > d->largest_file)
            d->largest_file = (size_t)st.st_size;
        if (census)
            ltc_alpha_census_add(census, &fr.image);
    }
    tool_arena_free(&probe);
    if (d->frame.block)
        tool_arena_free(&d->frame);
    return tool_arena_init(&d->frame, d->frame_peak + LTC_ARENA_BASE_ALIGN);
}

ltc_status tool_dataset_read(tool_dataset *d, uint32_t f, ltc_frame *out, ltc_error *err)
{
    ltc_arena a;
    if (!d->frame.block)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "frame %u: the frames were not measured (internal)", (unsigned)f);
    block_arena(&d->frame, &a);
    return read_into(d, f, &a, out, err);
}

int tool_dataset_frame(tool_dataset *d, const char *prog, uint32_t f, ltc_frame *out)
{
    ltc_error err;
    if (!d->frame.block && tool_dataset_measure(d, prog, NULL))
        return 1;
    if (tool_dataset_read(d, f, out, &err) != LTC_OK) {
        fprintf(stderr, "%s: %s\n", prog, err.message);
        return 1;
    }
    return 0;
}

void tool_dataset_free(tool_dataset *d)
{
    if (d->frame.block)
        tool_arena_free(&d->frame);
    memset(d, 0, sizeof *d);
}
