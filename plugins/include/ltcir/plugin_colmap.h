/* ltcir/plugin_colmap.h -- COLMAP reconstructions (library ltcir::plugin_colmap): cameras.txt / images.txt
 * or their binary forms cameras.bin / images.bin (points3D is not read), in COLMAP's layout of a model folder
 * (`.../sparse/0`) with the photographs in an image folder (`.../images`).
 *
 * Cameras: SIMPLE_PINHOLE (f, cx, cy), PINHOLE (fx, fy, cx, cy), SIMPLE_RADIAL (f, cx, cy, k), RADIAL (f, cx,
 * cy, k1, k2) and OPENCV (fx, fy, cx, cy, k1, k2, p1, p2) become ltc_camera's intrinsics and distortion
 * (ltcir/camera.h; COLMAP's pixel convention is ltcir's, the centre of the top-left pixel at (0.5, 0.5)); any
 * other model is LTC_ERR_UNSUPPORTED naming it and its camera. Each camera has its own size, so frames may
 * differ in size (ltc_dataset.width / height are then 0).
 * Images: COLMAP's pose is world-to-camera, X_cam = R(q) X + t with the camera looking down +Z, +Y down; it
 * becomes ltcir's camera-to-world c2w = [R^T diag(1, -1, -1) | -R^T t] (docs/conventions.md, "Cameras"),
 * computed in double. The quaternion (qw, qx, qy, qz) is normalised (a zero one is refused). Frames are sorted
 * by image name; `file_path` is the name as COLMAP stores it (relative to the image folder).
 * Then, optionally, a similarity x' = s Q x + T (the model's frame to the mesh's) and a choice of world up
 * (ltc_world_up) are applied to every camera, in that order; `applied` reports the whole transform.
 *
 * Checks (LTC_ERR_FORMAT unless said, every message names the file and the line, record or image): counts
 * against the load limits (cameras and images: max_frames; image sizes: the image limits) before memory is
 * taken, every binary record inside the file, text lines of at most 64 KiB before the points (the points line
 * of an image is skipped, any length), duplicate camera or image ids, duplicate image names, an image whose
 * camera the cameras file lacks, non-finite or out-of-range numbers (f, fx, fy > 0; cx, cy finite; distortion
 * within +-1e4), a photograph whose size is not its camera's, a mask of another size than its photograph.
 */
#ifndef LTCIR_PLUGIN_COLMAP_H
#define LTCIR_PLUGIN_COLMAP_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Which direction becomes the world's +Z (docs/conventions.md, "World frame"), after the similarity. */
typedef enum ltc_world_up {
    LTC_WORLD_UP_Z = 0,     /* the model's +Z: coordinates as stored (the default) */
    LTC_WORLD_UP_Y = 1,     /* the model's +Y, mapped as a glTF is: (x, y, z) -> (x, -z, y) */
    LTC_WORLD_UP_NEG_Y = 2, /* the model's -Y, (x, y, z) -> (x, z, -y): a capture whose first camera was upright
                               (COLMAP's image y axis points down) */
    LTC_WORLD_UP_AUTO = 3   /* the mean of the cameras' up directions (their -Y), rotated onto +Z by the
                               smallest rotation; refused when it is shorter than 0.2 (no common up) */
} ltc_world_up;

typedef struct ltc_colmap_options {
    uint32_t has_similarity;
    double similarity[16];   /* row-major 4 x 4, [s Q | T; 0 0 0 1] (ltc_similarity_parse) */
    uint32_t world_up;       /* ltc_world_up */
    double applied[16];      /* out: world = applied x model (the similarity, then the up rotation) */
} ltc_colmap_options;

/* What the reconstruction held besides the dataset (ltcir info prints it). */
typedef struct ltc_colmap_summary {
    uint32_t binary;          /* 1: the .bin files were read */
    uint32_t cameras;         /* records of the cameras file */
    uint32_t unused_cameras;  /* of those, used by no image */
    uint32_t model_frames[5]; /* frames per camera model: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV */
    uint64_t points2d;        /* 2D observations listed with the images */
    uint32_t masks;           /* frames that got a mask image */
} ltc_colmap_summary;

const ltc_plugin *ltc_plugin_colmap(void);

/* Parse a reconstruction from memory: the cameras and images files (both text, or both binary) into *out.
 * `images` (an io whose open serves the photographs' names, may be NULL with LTC_LOAD_SKIP_FRAMES) loads each
 * frame (ltcir/plugin_frame.h); `masks` (may be NULL) serves the masks "NAME.png" (COLMAP's layout: the mask
 * of images/a/b.jpg is masks/a/b.jpg.png; a frame without one has none); LTC_LOAD_ALPHA_MASK takes a frame's
 * alpha instead. `names` ("cameras.txt", "images.txt" or the .bin names, for messages; NULL: those). `copt`
 * and `summary` may be NULL. */
ltc_status ltc_colmap_load_memory(const void *cameras, size_t cameras_size, const void *images_file,
                                  size_t images_size, int binary, const char *const names[2], const ltc_io *images,
                                  const ltc_io *masks, ltc_colmap_options *copt, const ltc_load_options *opt,
                                  ltc_arena *arena, ltc_dataset *out, ltc_colmap_summary *summary, ltc_error *err);

/* A similarity transform from text: 12 or 16 numbers (a 3 x 4 or 4 x 4 row-major matrix; blanks, commas and
 * '#' comments to the end of a line between them), whose 3 x 3 part is s Q (s > 0, Q a rotation within 1e-5;
 * a reflection is refused) and, for 16, last row 0 0 0 1. Into m (row-major 4 x 4). `name` for messages. */
ltc_status ltc_similarity_parse(const void *text, size_t n, const char *name, double m[16], ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
