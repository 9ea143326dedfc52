/* ltcir/plugin_nerf.h -- NeRF-synthetic datasets (docs/conventions.md) with cJSON (library ltcir::plugin_nerf).
 *
 * A transforms_*.json holds camera_angle_x (radians in (0, pi); required unless fl_x is given), optional w
 * and h (together; whole numbers in 1..the image limits), fl_x, fl_y, cx, cy (pixels, positive), and
 * frames[] of {file_path, transform_matrix (4x4 camera-to-world, row-major)}. A field that is present with an
 * invalid value is refused (LTC_ERR_FORMAT, the message names it), never taken for absent. Each frame's
 * image is opened through io->open relative to the JSON's folder (a leading "./" is dropped; a path without
 * extension tries ".png" then ".exr"), and loaded with the registry of the options if given, else with the
 * EXR (linear RGBA) and PNG (sRGB-decoded) plugins linked here. Every frame must have the same size, equal to
 * w x h when those are given. With LTC_LOAD_SKIP_FRAMES only the cameras are built (the first frame's
 * header is read when w / h are absent). Caps: max_frames, the JSON size (max_file_bytes), path length
 * (4096), the JSON nesting (cJSON's limit, 1000), plus every image limit for the frames. Every
 * transform_matrix must pass ltc_camera_validate (finite, last row 0 0 0 1, orthonormal rotation).
 */
#ifndef LTCIR_PLUGIN_NERF_H
#define LTCIR_PLUGIN_NERF_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

const ltc_plugin *ltc_plugin_nerf(void);

/* `json` / `size`: the transforms file; `io` (may be NULL with LTC_LOAD_SKIP_FRAMES and w / h present)
 * opens the frames. */
ltc_status ltc_nerf_load(const void *json, size_t size, const ltc_io *io, const ltc_load_options *opt,
                         ltc_arena *arena, ltc_dataset *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
