/* ltcir info FILE -- what the plugins read from FILE, one `name value` a line:
 *   mesh:    format vertices triangles primitives materials textures bbox_min bbox_max (world frame, x,y,z)
 *            has_uv has_normals has_colors has_roughness_metallic (the per-vertex material) draco
 *            empty (1 when the mesh has no triangles: it loads, for inspection, with a warning)
 *   image:   format width height channels min max nan_count (over every sample of every channel; min / max
 *            of the finite ones)
 *   dataset (a transforms JSON, or a COLMAP model folder / file, through ltc_load_dataset_path): format
 *            frames width height (0 0 when the frames differ in size) camera_angle_x (frame 0's) sizes
 *            (WxH:count,...) focal_min focal_max distorted_frames centre_min centre_max (camera centres, x,y,z)
 *            then, with the frames loaded (not --cameras-only): ldr_frames saturated_pixels black_pixels
 *            exif_frames exposure_min exposure_max masked_frames masked_pixels; for COLMAP also model_dir
 *            images_dir binary cameras unused_cameras camera_models (NAME:frames,...) points2d
 * then arena_peak_bytes. What the loader dropped or found suspicious but loaded anyway (ltc_load_options'
 * warning): one "warning MESSAGE" line each on stderr. A file that cannot be read: exit status 1 and one
 * line on stderr, "ltcir info: FILE: problem". */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "commands.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_dataset.h"
#include "ltcir/plugin_file.h"
#include "tool.h"
#include "tool_args.h"

/* the loader's warnings, printed after a successful load (a failed one prints only its error line) */
#define INFO_MAX_WARNINGS 32
typedef struct info_warnings {
    char msg[INFO_MAX_WARNINGS][LTC_ERROR_MESSAGE_MAX];
    unsigned n, more;
} info_warnings;

static void on_warning(void *user, const char *message)
{
    info_warnings *w = (info_warnings *)user;
    if (w->n < INFO_MAX_WARNINGS)
        snprintf(w->msg[w->n++], sizeof w->msg[0], "%s", message);
    else
        w->more++;
}

/* a dataset path: a transforms JSON, a folder, or a COLMAP file */
static int dataset_like(const char *path)
{
    struct stat st;
    const char *base = strrchr(path, '/');
    size_t n = strlen(path);
    base = base ? base + 1 : path;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return 1;
    if (strcmp(base, "cameras.txt") == 0 || strcmp(base, "images.txt") == 0 || strcmp(base, "cameras.bin") == 0 ||
        strcmp(base, "images.bin") == 0)
        return 1;
    return n >= 5 && strcmp(path + n - 5, ".json") == 0;
}

static void print_dataset(const ltc_dataset *ds, const ltc_dataset_options *dopt, int frames_loaded)
{
    uint32_t f, k, nsizes = 0, distorted = 0, ldr = 0, exif = 0, masked_frames = 0;
    uint32_t sw[8], sh[8], sc[8];
    uint64_t sat = 0, black = 0, masked = 0;
    double fmin = HUGE_VAL, fmax = 0.0, emin = HUGE_VAL, emax = 0.0, cmin[3], cmax[3];
    int more_sizes = 0;
    for (k = 0; k < 3; k++)
        cmin[k] = HUGE_VAL, cmax[k] = -HUGE_VAL;
    for (f = 0; f < ds->frame_count; f++) {
        const ltc_frame *fr = &ds->frames[f];
        const ltc_camera *c = &fr->camera;
        for (k = 0; k < nsizes; k++)
            if (sw[k] == c->width && sh[k] == c->height)
                break;
        if (k < nsizes)
            sc[k]++;
        else if (nsizes < 8)
            sw[nsizes] = c->width, sh[nsizes] = c->height, sc[nsizes++] = 1;
        else
            more_sizes = 1;
        fmin = fmin < c->fx ? fmin : c->fx;
        fmax = fmax > c->fx ? fmax : c->fx;
        distorted += c->distortion[0] != 0.0f || c->distortion[1] != 0.0f || c->distortion[2] != 0.0f ||
                     c->distortion[3] != 0.0f;
        for (k = 0; k < 3; k++) {
            double v = c->c2w[4 * k + 3];
            cmin[k] = cmin[k] < v ? cmin[k] : v;
            cmax[k] = cmax[k] > v ? cmax[k] : v;
        }
        if (fr->clip) {
            ldr++;
            sat += fr->saturated_count;
            black += fr->black_count;
        }
        if (fr->exposure > 0.0f) {
            exif++;
            emin = emin < fr->exposure ? emin : fr->exposure;
            emax = emax > fr->exposure ? emax : fr->exposure;
        }
        if (fr->mask.data) {
            masked_frames++;
            masked += fr->masked_count;
        }
    }
    printf("format %s\nframes %u\nwidth %u\nheight %u\n", dopt->format, ds->frame_count, ds->width, ds->height);
    tool_print_value("camera_angle_x", (double)ds->camera_angle_x);
    printf("sizes ");
    for (k = 0; k < nsizes; k++)
        printf("%s%ux%u:%u", k ? "," : "", sw[k], sh[k], sc[k]);
    printf("%s\n", more_sizes ? ",..." : "");
    tool_print_value("focal_min", fmin);
    tool_print_value("focal_max", fmax);
    printf("distorted_frames %u\n", distorted);
    printf("centre_min %.9g,%.9g,%.9g\ncentre_max %.9g,%.9g,%.9g\n", cmin[0], cmin[1], cmin[2], cmax[0], cmax[1],
           cmax[2]);
    if (frames_loaded) {
        printf("ldr_frames %u\nsaturated_pixels %llu\nblack_pixels %llu\nexif_frames %u\n", ldr,
               (unsigned long long)sat, (unsigned long long)black, exif);
        tool_print_value("exposure_min", exif ? emin : 0.0);
        tool_print_value("exposure_max", exif ? emax : 0.0);
        printf("masked_frames %u\nmasked_pixels %llu\n", masked_frames, (unsigned long long)masked);
    }
    if (strcmp(dopt->format, "colmap") == 0) {
        static const char *const models[5] = {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV"};
        int first = 1;
        printf("model_dir %s\n", dopt->model_dir);
        if (frames_loaded)
            printf("images_dir %s\n", dopt->images_found);
        printf("binary %u\ncameras %u\nunused_cameras %u\ncamera_models ", dopt->colmap.binary, dopt->colmap.cameras,
               dopt->colmap.unused_cameras);
        for (k = 0; k < 5; k++)
            if (dopt->colmap.model_frames[k]) {
                printf("%s%s:%u", first ? "" : ",", models[k], dopt->colmap.model_frames[k]);
                first = 0;
            }
        printf("\npoints2d %llu\n", (unsigned long long)dopt->colmap.points2d);
    }
}

/* The load of cmd_info (a dataset path or a file) measured by a first load (tools/common/tool.h, tool_measure),
 * with copies of its options, without their warnings. */
typedef struct info_load {
    const ltc_registry *reg;
    const char *path;
    const ltc_dataset_options *dopt;
    const ltc_load_options *opt;
} info_load;

static ltc_status info_load_run(void *user, ltc_arena *arena, ltc_error *err)
{
    const info_load *l = (const info_load *)user;
    ltc_dataset_options d = *l->dopt;
    ltc_load_options o = *l->opt;
    ltc_asset a;
    o.warning = NULL;
    if (dataset_like(l->path))
        return ltc_load_dataset_path(l->reg, l->path, &d, &o, arena, &a.dataset, err);
    return ltc_load_file(l->reg, l->path, &o, arena, &a, err);
}

static size_t load_bytes(const ltc_registry *reg, const char *path, const ltc_dataset_options *dopt,
                         const ltc_load_options *opt)
{
    info_load l;
    l.reg = reg;
    l.path = path;
    l.dopt = dopt;
    l.opt = opt;
    return tool_measure(info_load_run, &l, TOOL_LOAD_FIRST_BYTES(tool_file_size(path)));
}

int cmd_info(int argc, char **argv)
{
    const char *path = NULL, *images_dir = NULL, *masks_dir = NULL, *similarity = NULL;
    const char *world_up = "z", *mesh_up = "y";
    int cameras_only = 0, alpha_mask = 0;
    ltc_dataset_options dopt;
    unsigned long arena_mb = 0;
    ltc_registry reg;
    ltc_error err;
    ltc_asset a;
    tool_arena ta;
    ltc_status s;
    ltc_load_options opt;
    static info_warnings warnings;
    unsigned w;
    int rc;
    tool_opt opts[] = {
        TOOL_UINT("--arena-mb", "N", &arena_mb, 0, 1u << 20,
                  "the arena for the file's contents, in MiB; 0: the bytes its load takes, measured by a first load"),
        TOOL_STRING("--mesh-up", "y|z", &mesh_up, "OBJ / PLY meshes: y = Y up as a glTF, mapped (x, y, z) -> "
                    "(x, -z, y); z = Z-up coordinates used as they are (a reconstruction's own)"),
        TOOL_FLAG("--cameras-only", &cameras_only, "datasets: read the cameras, not the frames (image sizes "
                  "from the dataset, else from each frame's header)"),
        TOOL_STRING("--images", "DIR", &images_dir, "COLMAP: the photographs' folder (default: `images` beside "
                    "the model's `sparse` folder, as COLMAP lays it out)"),
        TOOL_STRING("--masks", "DIR", &masks_dir, "COLMAP: the masks' folder, NAME.png per photograph (default: "
                    "`masks` beside the image folder, when it exists)"),
        TOOL_FLAG("--alpha-mask", &alpha_mask, "datasets: a frame's alpha is its mask (frames without a mask "
                  "image)"),
        TOOL_STRING("--similarity", "FILE", &similarity, "COLMAP: a 3x4 or 4x4 similarity (s R | t) from the "
                    "model to the mesh's frame, applied to the cameras"),
        TOOL_STRING("--world-up", "z|y|-y|auto", &world_up, "COLMAP: the model's direction that becomes the "
                    "world's +Z, after the similarity (auto: the cameras' mean up)"),
    };
    tool_cmd c = TOOL_CMD("ltcir info",
                          "What the plugins read from FILE (.exr, .png, .jpg, .gltf, .glb, .drc, .obj, .ply, a NeRF "
                          "transforms JSON, or a COLMAP model: its folder (.../sparse/0), a project folder holding "
                          "sparse/0, or one of its files), one `name value` a line, then arena_peak_bytes; the "
                          "loader's warnings (dropped primitives, an empty mesh) as `warning ...` lines on stderr. A "
                          "file that cannot be read: exit status 1 and one line on stderr.",
                          opts);
    c.args = "FILE";
    c.min_args = c.max_args = 1;
    c.arg = &path;
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    ltc_error_clear(&err);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, "ltcir info: %s\n", err.message);
        return 1;
    }
    if (tool_arena_init(&ta, (size_t)arena_mb << 20)) /* 0: sized below, once the load's options are known */
        return 1;
    memset(&opt, 0, sizeof opt);
    opt.version = LTC_PLUGIN_ABI_VERSION;
    opt.warning = on_warning;
    opt.warning_user = &warnings;
    memset(&dopt, 0, sizeof dopt);
    if (strcmp(mesh_up, "z") == 0) {
        opt.flags |= LTC_LOAD_MESH_Z_UP;
    } else if (strcmp(mesh_up, "y") != 0) {
        fprintf(stderr, "ltcir info: --mesh-up is y or z, not '%s'\n", mesh_up);
        tool_arena_free(&ta);
        return 2;
    }
    if (strcmp(world_up, "z") == 0)
        dopt.world_up = LTC_WORLD_UP_Z;
    else if (strcmp(world_up, "y") == 0)
        dopt.world_up = LTC_WORLD_UP_Y;
    else if (strcmp(world_up, "-y") == 0)
        dopt.world_up = LTC_WORLD_UP_NEG_Y;
    else if (strcmp(world_up, "auto") == 0)
        dopt.world_up = LTC_WORLD_UP_AUTO;
    else {
        fprintf(stderr, "ltcir info: --world-up is z, y, -y or auto, not '%s'\n", world_up);
        tool_arena_free(&ta);
        return 2;
    }
    if (cameras_only)
        opt.flags |= LTC_LOAD_SKIP_FRAMES;
    if (alpha_mask)
        opt.flags |= LTC_LOAD_ALPHA_MASK;
    dopt.images_dir = images_dir;
    dopt.masks_dir = masks_dir;
    dopt.similarity_file = similarity;
    if (!arena_mb && tool_arena_reserve(&ta, load_bytes(&reg, path, &dopt, &opt))) {
        tool_arena_free(&ta);
        return 1;
    }
    if (dataset_like(path)) {
        memset(&a, 0, sizeof a);
        s = ltc_load_dataset_path(&reg, path, &dopt, &opt, &ta.arena, &a.dataset, &err);
        a.kind = LTC_ASSET_DATASET;
        if (s == LTC_OK)
            snprintf(a.format, sizeof a.format, "%s", dopt.format);
    } else {
        s = ltc_load_file(&reg, path, &opt, &ta.arena, &a, &err);
        if (s == LTC_OK && a.kind == LTC_ASSET_DATASET)
            snprintf(dopt.format, sizeof dopt.format, "%s", a.format);
    }
    if (s != LTC_OK) {
        /* one line: the message names the file already when it comes from the file layer */
        if (strncmp(err.message, path, strlen(path)) == 0)
            fprintf(stderr, "ltcir info: %s (%s)\n", tool_esc(err.message), ltc_status_str(s));
        else
            fprintf(stderr, "ltcir info: %s: %s (%s)\n", tool_esc(path), err.message[0] ? tool_esc(err.message) : "cannot read",
                    ltc_status_str(s));
        tool_arena_free(&ta);
        return 1;
    }
    for (w = 0; w < warnings.n; w++)
        fprintf(stderr, "warning %s\n", tool_esc(warnings.msg[w])); /* they quote the file: names, URIs */
    if (warnings.more)
        fprintf(stderr, "warning %u more warnings\n", warnings.more);
    if (a.kind != LTC_ASSET_DATASET)
        printf("format %s\n", a.format);
    if (a.kind == LTC_ASSET_MESH) {
        const ltc_mesh *m = &a.mesh;
        uint32_t p;
        int draco = 0;
        for (p = 0; p < m->primitive_count; p++)
            draco |= m->primitives[p].draco != 0;
        printf("vertices %u\ntriangles %u\nprimitives %u\nmaterials %u\ntextures %u\n", m->vertex_count,
               m->index_count / 3, m->primitive_count, m->material_count, m->texture_count);
        /* + 0.0: a -0 (the glTF mapping's -z of a 0) prints as 0 */
        printf("bbox_min %.9g,%.9g,%.9g\n", (double)m->bbox_min[0] + 0.0, (double)m->bbox_min[1] + 0.0,
               (double)m->bbox_min[2] + 0.0);
        printf("bbox_max %.9g,%.9g,%.9g\n", (double)m->bbox_max[0] + 0.0, (double)m->bbox_max[1] + 0.0,
               (double)m->bbox_max[2] + 0.0);
        printf("has_uv %d\nhas_normals %d\nhas_colors %d\nhas_roughness_metallic %d\ndraco %d\n", m->uvs != NULL,
               m->normals != NULL, m->colors != NULL, m->roughness_metallic != NULL, draco);
        printf("empty %d\n", m->index_count == 0);
    } else if (a.kind == LTC_ASSET_IMAGE) {
        ltc_image_stats st;
        ltc_image_stats_compute(&a.image, &st, NULL);
        printf("width %u\nheight %u\nchannels %u\n", a.image.width, a.image.height, a.image.channels);
        tool_print_value("min", (double)st.min);
        tool_print_value("max", (double)st.max);
        printf("nan_count %zu\n", st.nan_count);
    } else if (a.kind == LTC_ASSET_DATASET) {
        print_dataset(&a.dataset, &dopt, !cameras_only);
    }
    printf("arena_peak_bytes %zu\n", ltc_arena_high_water(&ta.arena));
    tool_arena_free(&ta);
    return 0;
}
