/* ltcir/plugin_dataset.h -- "a dataset path": a NeRF-style transforms JSON or a COLMAP model folder, one entry
 * point for the tools (library ltcir::plugin_all).
 *
 * ltc_load_dataset_path takes
 *   - a file: a transforms JSON (ltcir/plugin_nerf.h; frames relative to its folder), or a COLMAP file
 *     (cameras.txt, images.bin, ...: its folder is the model);
 *   - a folder: a COLMAP model (cameras.bin + images.bin, else cameras.txt + images.txt; both forms present:
 *     the binary one, as COLMAP reads them), or a COLMAP project holding one in sparse/0 or sparse/.
 * A COLMAP model's photographs are found where COLMAP lays them out -- `images` beside its `sparse` folder,
 * i.e. MODEL/../../images for .../sparse/0 and MODEL/../images for .../sparse -- or in images_dir; masks in
 * masks_dir or else `masks` beside the image folder when that exists (the mask of images/a/b.jpg is
 * masks/a/b.jpg.png; photographs without one have none). Image and mask names are refused when absolute or
 * leaving their folder (ltc_path_is_contained).
 */
#ifndef LTCIR_PLUGIN_DATASET_H
#define LTCIR_PLUGIN_DATASET_H

#include "ltcir/plugin.h"
#include "ltcir/plugin_colmap.h"
#include "ltcir/plugin_file.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ltc_dataset_options {
    const char *images_dir;       /* COLMAP: the photographs' folder; NULL: COLMAP's layout (above) */
    const char *masks_dir;        /* COLMAP: the masks' folder; NULL: `masks` beside the image folder, if any */
    const char *similarity_file;  /* COLMAP: a similarity to the mesh's frame (ltc_similarity_parse), or NULL */
    uint32_t world_up;            /* COLMAP: ltc_world_up (0: as stored) */
    /* out: */
    char format[16];              /* "nerf" or "colmap" */
    char model_dir[1024];         /* COLMAP: the model folder read (truncated if longer) */
    char images_found[1024];      /* COLMAP: the image folder used ("" with LTC_LOAD_SKIP_FRAMES) */
    ltc_colmap_summary colmap;    /* COLMAP: what else the reconstruction held */
    double applied[16];           /* COLMAP: world = applied x model (identity for NeRF) */
    char masks_found[1024];       /* COLMAP: the mask folder used, "" without one */
} ltc_dataset_options;

/* Load the dataset at `path` (above) into *out; `reg` (may be NULL) becomes opt->registry for frames of other
 * formats. `dopt` may be NULL (defaults, no outputs). Messages name the file and the item at fault. */
ltc_status ltc_load_dataset_path(const ltc_registry *reg, const char *path, ltc_dataset_options *dopt,
                                 const ltc_load_options *opt, ltc_arena *arena, ltc_dataset *out, ltc_error *err);

/* Frames one at a time. A dataset loaded with LTC_LOAD_SKIP_FRAMES | LTC_LOAD_RESOLVE_FRAMES holds its cameras
 * and where each frame's image and mask are; this reads frame f's (a copy of the dataset's frame: its camera,
 * resolved_path and mask_path) into arena memory as the full load would (the image, its clip flags, EXIF and
 * exposure, the mask or with LTC_LOAD_ALPHA_MASK the alpha's), checking the image against the camera's size.
 * `path` and `dopt` are those of the ltc_load_dataset_path call; `watch` (may be NULL) hears of every file
 * opened. Messages name the file. */
ltc_status ltc_dataset_load_frame(const char *path, const ltc_dataset_options *dopt, const ltc_load_options *opt,
                                  const ltc_file_watch *watch, ltc_arena *arena, ltc_frame *f, ltc_error *err);

/* Apply a similarity a (row-major 4 x 4, as ltc_dataset_options.applied) to a mesh in place: positions
 * p -> A p + t, normals by A's rotation (renormalised), bounds recomputed. So that a mesh in the model's
 * coordinates (loaded with LTC_LOAD_MESH_Z_UP) follows the cameras. LTC_ERR_INVALID_ARG for a matrix that
 * is not finite or has a non-positive determinant. */
ltc_status ltc_mesh_apply_similarity(ltc_mesh *mesh, const double a[16], ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
