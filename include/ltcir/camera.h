/* ltcir/camera.h -- pinhole cameras and multiview datasets (NeRF-synthetic conventions, docs/conventions.md).
 *
 * Camera frame: the camera looks down its -Z axis, +Y is up, +X right. `c2w` is the camera-to-world 4x4
 * matrix in row-major order (c2w[4 * row + col]), exactly the dataset's `transform_matrix`; world is Z up.
 * Pixel (i, j) (row i from the top, column j) has its centre at image coordinates (x, y) = (j + 0.5, i + 0.5).
 * Intrinsics: fx = fl_x when given, else 0.5 * width / tan(0.5 * camera_angle_x); fy = fl_y, else fx;
 * cx = cx, else width / 2; cy = cy, else height / 2. Without distortion the ray through image point (x, y)
 * has camera-space direction ((x - cx) / fx, -(y - cy) / fy, -1).
 *
 * Lens distortion (docs/conventions.md, "Lens distortion"): OpenCV's / COLMAP's model with radial k1, k2 and
 * tangential p1, p2 in normalised coordinates (u, v) = (X / -Z, -Y / -Z) (image x right, y down). A point
 * (u, v) is seen at (u', v') = D(u, v):
 *     r2 = u^2 + v^2,  s = k1 r2 + k2 r2^2,
 *     u' = u (1 + s) + 2 p1 u v + p2 (r2 + 2 u^2),   v' = v (1 + s) + 2 p2 u v + p1 (r2 + 2 v^2),
 * image point x = fx u' + cx, y = fy v' + cy. COLMAP's PINHOLE / SIMPLE_PINHOLE have no distortion,
 * SIMPLE_RADIAL k1 alone, RADIAL k1 and k2, OPENCV all four. Rays invert D by Newton's method (the photographs
 * are never resampled); projection applies D.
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
    float distortion[4];      /* k1, k2, p1, p2 (see above); all 0: an ideal pinhole */
} ltc_camera;

/* The undistortion's stopping rule: Newton steps stop once a step moves (u, v) by at most
 * LTC_CAMERA_UNDISTORT_TOL x max(1, |u|, |v|) (about 4 float ulps: float Newton ends in a 2-ulp cycle) in
 * either coordinate, and give up after LTC_CAMERA_UNDISTORT_ITERS steps. Measured (tests/core/test_camera.c,
 * four COLMAP-style lenses up to 4032 x 3024, every point of a grid reaching the corners): distorted back in
 * double, the result lands within 1.9e-4 pixels of the image point it came from. */
#define LTC_CAMERA_UNDISTORT_TOL 5e-7f
#define LTC_CAMERA_UNDISTORT_ITERS 30

/* Fill the intrinsics from a horizontal field of view and optional overrides (pass a value <= 0 or a NaN
 * for "absent"), and clear the distortion (set `distortion` afterwards for a distorted lens). c2w is left as
 * it is. LTC_ERR_INVALID_ARG for zero sizes or a field of view outside (0, pi) when no fl_x is given. */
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
 * unit direction. With distortion, the direction is that of ltc_camera_undistort's (u, v) (its best estimate
 * where the undistortion does not converge). */
void ltc_camera_ray(const ltc_camera *cam, float x, float y, float origin[3], float dir[3]);

/* The lens model alone: image point (x, y) -> the undistorted normalised coordinates (u, v) above, i.e.
 * the (u, v) with D(u, v) = ((x - cx) / fx, (y - cy) / fy); the camera-space ray direction is (u, -v, -1).
 * Without distortion that is exact; with it, Newton's method from (u', v') with the stopping rule above.
 * Returns 1 when it converged, 0 when it did not (the image point lies beyond where D can be inverted, e.g.
 * past the fold of a strong barrel distortion; *u, *v then hold the last estimate). */
int ltc_camera_undistort(const ltc_camera *cam, float x, float y, float *u, float *v);
/* The forward model: normalised (u, v) -> image point (x, y) = (fx u' + cx, fy v' + cy), (u', v') = D(u, v). */
void ltc_camera_distort(const ltc_camera *cam, float u, float v, float *x, float *y);

/* Project a world point: image coordinates (x, y) (through the distortion) and depth along the view
 * direction (> 0 in front). Returns 0 for a point behind or on the camera plane (x, y untouched), 1
 * otherwise. Assumes c2w is a rigid transform (rotation + translation), as in NeRF datasets. */
int ltc_camera_project(const ltc_camera *cam, const float p[3], float *x, float *y, float *depth);

/* Whether the axis-aligned box [bmin, bmax] may be in the camera's view: 0 when all eight corners lie behind the
 * camera plane or beyond one side of the field (the pinhole's, enlarged by half the image on every side, so that
 * a distorted lens's wider edge stays inside), 1 otherwise. Conservative: 1 does not promise a visible pixel, 0
 * means none (for lenses within that margin). What ltcir render checks before a job whose cameras miss the mesh. */
int ltc_camera_sees_box(const ltc_camera *cam, const float bmin[3], const float bmax[3]);

/* Check intrinsics (finite, fx, fy > 0, sizes > 0, distortion coefficients finite and within +-1e4) and that
 * c2w is finite with last row (0, 0, 0, 1) within 1e-4 and an orthonormal rotation within 1e-3. */
ltc_status ltc_camera_validate(const ltc_camera *cam, ltc_error *err);

/* What a pixel of an LDR photograph (JPEG, 8- or 16-bit PNG) cannot tell: ltc_frame.clip bits. */
enum {
    LTC_CLIP_SATURATED = 1u, /* some channel at the top code: its value is only a lower bound */
    LTC_CLIP_BLACK = 2u      /* every channel at code 0: nothing is known of its colour */
};

/* The exposure fields of a photograph's EXIF (JPEG APP1): `present` has a bit for each one found. */
enum {
    LTC_EXIF_EXPOSURE_TIME = 1u, /* ExposureTime, seconds */
    LTC_EXIF_F_NUMBER = 2u,      /* FNumber */
    LTC_EXIF_ISO = 4u,           /* PhotographicSensitivity (ISOSpeedRatings) */
    LTC_EXIF_WHITE_BALANCE = 8u, /* WhiteBalance: 0 auto, 1 manual (EXIF keeps no gains) */
    LTC_EXIF_ORIENTATION = 16u   /* Orientation 1..8 (pixels are used as stored, never rotated) */
};

typedef struct ltc_exif {
    uint32_t present;         /* LTC_EXIF_* */
    float exposure_time, f_number, iso;
    uint32_t white_balance, orientation;
} ltc_exif;

typedef struct ltc_frame {
    ltc_camera camera;
    char *file_path;          /* as written in the dataset (relative, maybe without extension), NUL-terminated */
    char *resolved_path;      /* the file actually read (relative to the dataset's image folder), or NULL */
    ltc_image image;          /* the loaded frame (data NULL when frames were not loaded) */
    /* LDR photographs (JPEG, PNG); zeros / NULL for EXR frames and when frames were not loaded: */
    uint8_t *clip;            /* width x height LTC_CLIP_* bits, row-major */
    uint32_t saturated_count; /* pixels flagged LTC_CLIP_SATURATED */
    uint32_t black_count;     /* pixels flagged LTC_CLIP_BLACK */
    ltc_exif exif;
    /* The relative exposure the EXIF gives, ExposureTime x (ISO / 100) / FNumber^2 (a field that is absent
     * counts 1): linear pixel values scale with it. 0 when there is no ExposureTime. The pixels are not
     * divided by it. */
    float exposure;
    /* The frame's mask (docs/conventions.md, "Masks"), 1 channel in [0, 1], 0 = leave the pixel out: from a
     * separate mask image or, when asked for, the frame's alpha; data NULL without one. */
    char *mask_path;          /* the mask image read (relative, as resolved), or NULL (none, or the alpha) */
    ltc_image mask;
    uint32_t masked_count;    /* pixels whose mask is below 0.5: left out, never fitted */
} ltc_frame;

typedef struct ltc_dataset {
    uint32_t frame_count;
    uint32_t width, height;   /* common size of every frame; 0 x 0 when the frames differ in size (each frame's
                                 camera has its own) */
    float camera_angle_x;     /* frame 0's */
    ltc_frame *frames;
} ltc_dataset;

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_CAMERA_H */
