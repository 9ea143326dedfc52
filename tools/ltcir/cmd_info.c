/* ltcir info FILE -- what the plugins read from FILE, one `name value` a line:
 *   mesh:    format vertices triangles primitives materials textures bbox_min bbox_max (world frame, x,y,z)
 *            has_uv has_normals has_colors has_roughness_metallic (the per-vertex material) draco
 *   image:   format width height channels min max nan_count (over every sample of every channel; min / max
 *            of the finite ones)
 *   dataset: format frames width height camera_angle_x (frames are loaded and checked too)
 *            empty (1 when the mesh has no triangles: it loads, for inspection, with a warning)
 * then arena_peak_bytes. What the loader dropped or found suspicious but loaded anyway (ltc_load_options'
 * warning): one "warning MESSAGE" line each on stderr. A file that cannot be read: exit status 1 and one
 * line on stderr, "ltcir info: FILE: problem". */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "ltcir/plugin_all.h"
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

int cmd_info(int argc, char **argv)
{
    const char *path = NULL;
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
    };
    tool_cmd c = TOOL_CMD("ltcir info",
                          "What the plugins read from FILE (.exr, .png, .gltf, .glb, .drc or a NeRF "
                          "transforms_*.json), one `name value` a line, then arena_peak_bytes; the loader's warnings "
                          "(dropped primitives, an empty mesh) as `warning ...` lines on stderr. A file that cannot "
                          "be read: exit status 1 and one line on stderr.",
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
    if (tool_arena_init(&ta, arena_mb ? (size_t)arena_mb << 20 : tool_load_bytes(&reg, path, NULL)))
        return 1;
    memset(&opt, 0, sizeof opt);
    opt.version = LTC_PLUGIN_ABI_VERSION;
    opt.warning = on_warning;
    opt.warning_user = &warnings;
    s = ltc_load_file(&reg, path, &opt, &ta.arena, &a, &err);
    if (s != LTC_OK) {
        /* one line: the message names the file already when it comes from the file layer */
        if (strncmp(err.message, path, strlen(path)) == 0)
            fprintf(stderr, "ltcir info: %s (%s)\n", err.message, ltc_status_str(s));
        else
            fprintf(stderr, "ltcir info: %s: %s (%s)\n", path, err.message[0] ? err.message : "cannot read",
                    ltc_status_str(s));
        tool_arena_free(&ta);
        return 1;
    }
    for (w = 0; w < warnings.n; w++)
        fprintf(stderr, "warning %s\n", warnings.msg[w]);
    if (warnings.more)
        fprintf(stderr, "warning %u more warnings\n", warnings.more);
    printf("format %s\n", a.format);
    if (a.kind == LTC_ASSET_MESH) {
        const ltc_mesh *m = &a.mesh;
        uint32_t p;
        int draco = 0;
        for (p = 0; p < m->primitive_count; p++)
            draco |= m->primitives[p].draco != 0;
        printf("vertices %u\ntriangles %u\nprimitives %u\nmaterials %u\ntextures %u\n", m->vertex_count,
               m->index_count / 3, m->primitive_count, m->material_count, m->texture_count);
        printf("bbox_min %.9g,%.9g,%.9g\n", (double)m->bbox_min[0], (double)m->bbox_min[1], (double)m->bbox_min[2]);
        printf("bbox_max %.9g,%.9g,%.9g\n", (double)m->bbox_max[0], (double)m->bbox_max[1], (double)m->bbox_max[2]);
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
        printf("frames %u\nwidth %u\nheight %u\n", a.dataset.frame_count, a.dataset.width, a.dataset.height);
        tool_print_value("camera_angle_x", (double)a.dataset.camera_angle_x);
    }
    printf("arena_peak_bytes %zu\n", ltc_arena_high_water(&ta.arena));
    tool_arena_free(&ta);
    return 0;
}
