/* ltcir/camera.h -- pinhole cameras and multiview datasets (NeRF-synthetic conventions, docs/conventions.md).
 *
 * Camera frame: the camera looks down its -Z axis, +Y is up, +X right. `c2w` is the camera-to-world 4x4
 * matrix in row-major order (c2w[4 * row + col]), exactly the dataset's `transform_matrix`; world is Z up.
 * Pixel (i, j) (row i from the top, column j) has its centre at image coordinates (x, y) = (j + 0.5, i + 0.5).
 * Intrinsics: fx = fl_x when given, else 0.5 * width / tan(0.5 * camera_angle_x); fy = fl_y, else fx;
 * cx = cx, else width / 2; cy = cy, else height / 2. The ray through image point (x, y) has camera-space
 * direction ((x - cx) / fx, -(y - cy) / fy, -1).
 */
#ifndef LTCIR_CAMERA_H
#define LTCIR_CAMERA_H

#include <stddef.h>
#include <stdint.h>
#include "arena.h"
#include "image.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ltc_camera {
    uint32_t width, height;   /* pixels */
    float fx, fy, cx, cy;     /* pixels */
    float camera_angle_x;     /* horizontal field of view, radians (recomputed from fx when fl_x is given) */
    float c2w[16];            /* row-major camera-to-world */
} ltc_camera;

/* Fill the intrinsics from a horizontal field of view and optional overrides (pass a value <= 0 or a NaN
 * for "absent"). LTC_ERR_INVALID_ARG for zero sizes or a field of view outside (0, pi) when no fl_x is given. */
ltc_status ltc_camera_intrinsics(ltc_camera *cam, uint32_t width, uint32_t height, float camera_angle_x,
                                 float fl_x, float fl_y, float cx, float cy, ltc_error *err);

/* A camera of width x height pixels with horizontal field of view fov_x (radians; the intrinsics as
 * ltc_camera_intrinsics gives them without overrides) at `eye`, looking at `target`, the world's +Z up in the
 * image (+Y when the view is within about 0.8 degrees of straight up or down): c2w's columns are right = f x up
 * normalised, up' = right x f, back = -f and eye, f = the unit direction from eye to target. How the datasets'
 * cameras are aimed (docs/conventions.md). LTC_ERR_INVALID_ARG for what ltc_camera_intrinsics refuses, a
 * non-finite eye or target, or eye == target. */
ltc_status ltc_camera_look_at(ltc_camera *cam, uint32_t width, uint32_t height, float fov_x, const float eye[3],
                              const float target[3], ltc_error *err);

/* The world-space ray through image point (x, y): origin = the camera centre (c2w's last column), dir =
 * unit direction. */
void ltc_camera_ray(const ltc_camera *cam, float x, float y, float origin[3], float dir[3]);

/* Project a world point: image coordinates (x, y) and depth along the view direction (> 0 in front).
 * Returns 0 for a point behind or on the camera plane (x, y untouched), 1 otherwise. Assumes c2w is a
 * rigid transform (rotation + translation), as in NeRF datasets. */
int ltc_camera_project(const ltc_camera *cam, const float p[3], float *x, float *y, float *depth);

/* Check intrinsics (finite, fx, fy > 0, sizes > 0) and that c2w is finite with last row (0, 0, 0, 1)
 * within 1e-4 and an orthonormal rotation within 1e-3. */
ltc_status ltc_camera_validate(const ltc_camera *cam, ltc_error *err);

typedef struct ltc_frame {
    ltc_camera camera;
    char *file_path;          /* as written in the JSON (relative, maybe without extension), NUL-terminated */
    char *resolved_path;      /* the file actually read (relative to the JSON's folder), or NULL */
    ltc_image image;          /* the loaded frame (data NULL when frames were not loaded) */
} ltc_frame;

typedef struct ltc_dataset {
    uint32_t frame_count;
    uint32_t width, height;   /* common size of every frame (from w / h or the first image) */
    float camera_angle_x;
    ltc_frame *frames;
} ltc_dataset;

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_CAMERA_H */
