/* tools/ltcir/eval_split.h -- ltcir eval's pixel classes: the object pixels of a frame split into the ring
 * inside the silhouette and the interior (--ring N) and by material (--mesh M.glb: metal and dielectric from the
 * mesh's G-buffer in the frame's camera), with the PSNR of each class (docs/conventions.md, "Metrics": linear
 * values clamped to [0, 1], three channels, a non-finite prediction counted as 0).
 *
 *   object pixel   reference coverage >= the eval's --object-coverage (0.99)
 *   ring           an object pixel whose centre lies within N pixels (Euclidean, between pixel centres) of the
 *                  centre of a pixel of the frame that is not an object pixel (the image border is not a
 *                  silhouette); interior: the other object pixels
 *   metal          a pixel whose G-buffer point (the ray through the pixel's centre, supersample 1) has
 *                  metallic >= 0.5; dielectric: metallic < 0.5; a pixel whose centre ray misses the mesh is in
 *                  neither
 *   angle bin      (with the mesh) the object pixels by the incidence angle of their G-buffer point, acos(n.v)
 *                  in 10-degree bins, each by material too
 */
#ifndef LTC_CLI_EVAL_SPLIT_H
#define LTC_CLI_EVAL_SPLIT_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/ltcir.h"
#include "ltcir/plugin.h"
#include "ltcir/plugin_file.h"
#include "tool.h"
#include "tool_outputs.h"

/* regions x materials */
enum { EVAL_REGION_OBJECT = 0, EVAL_REGION_RING = 1, EVAL_REGION_INTERIOR = 2, EVAL_REGIONS = 3 };
enum { EVAL_MATERIAL_ANY = 0, EVAL_MATERIAL_METAL = 1, EVAL_MATERIAL_DIELECTRIC = 2, EVAL_MATERIALS = 3 };

/* incidence-angle bins of the material split: [10 k, 10 (k + 1)) degrees, theta = acos(n.v) of the pixel's
 * G-buffer point (shading normal) */
#define EVAL_ANGLE_BINS 9

typedef struct eval_split_frame {
    double sse[EVAL_REGIONS][EVAL_MATERIALS]; /* sum of squared errors of the clamped values, 3 channels */
    size_t pixels[EVAL_REGIONS][EVAL_MATERIALS];
    double angle_sse[EVAL_ANGLE_BINS][EVAL_MATERIALS]; /* object pixels by incidence angle (with a scene) */
    size_t angle_pixels[EVAL_ANGLE_BINS][EVAL_MATERIALS];
} eval_split_frame;

/* What the split needs besides the two images: the ring width (0: no ring split) and, for the material split,
 * a built scene of the mesh (NULL: none). */
typedef struct eval_split {
    unsigned ring;
    const ltc_scene *scene; /* &storage or NULL */
    ltc_scene storage;      /* of `mesh` (which it borrows) */
    ltc_mesh mesh;
} eval_split;

/* ltcir eval's set-up of the split: with mesh_path, the mesh loaded through `reg` (textures included; every file
 * it opens registered in `outs` as an input) into `data` and its scene built there; the scratch arena for the
 * dataset's frame size and a zeroed result per frame (*results, calloc'd: the caller frees it). 0, or 1 after a
 * message on stderr prefixed `prog`. */
int eval_split_setup(const char *prog, tool_outputs *outs, const ltc_registry *reg, const char *mesh_path,
                     unsigned ring, const ltc_dataset *ds, tool_arena *data, tool_arena *scratch, eval_split *s,
                     eval_split_frame **results);
/* Arena bytes of eval_split_compute for a width x height frame (exact, from offset 0): the object mask and,
 * with a scene, the G-buffer. */
size_t eval_split_bytes(const eval_split *s, uint32_t width, uint32_t height);
/* Classify the pixels of one frame and sum the errors of pred against ref. `camera` is the frame's (used only
 * with a scene). The arena is rewound before return. 0, or 1 after a message on stderr naming `frame_name`. */
int eval_split_compute(const eval_split *s, const ltc_image *pred, const ltc_image *ref, const ltc_camera *camera,
                       float coverage_min, const char *frame_name, ltc_arena *arena, eval_split_frame *out);
/* PSNR of one class: 10 log10(1 / MSE), +inf for an exact match, NaN without pixels. */
double eval_split_psnr(const eval_split_frame *r, int region, int material);
/* The table of the dataset's frames (r[k] for frame k) and their mean PSNR per class (over the frames where the
 * class has pixels), or the same as a JSON member `"split": {...}` preceded by ",\n" (inside the eval's object). */
void eval_split_print_text(const eval_split *s, const eval_split_frame *r, const ltc_dataset *ds);
void eval_split_print_json(const eval_split *s, const eval_split_frame *r, const ltc_dataset *ds);

#endif
