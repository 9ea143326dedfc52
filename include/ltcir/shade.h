/* ltcir/shade.h -- shading points of a glTF metallic-roughness surface under a gradation light mesh.
 *
 * A light mesh (ltcir/light.h) is a set of spherical triangles around the shading point (an environment:
 * directions, not positions) with linearly varying RGB radiance. Each point is shaded in
 * closed form: the diffuse part exactly (clipped-cosine moments), the specular part with the LTC lobe the
 * mapper gives for (incidence angle, roughness) and the gradation-specular approximation of integrate.h:
 *
 *     diffuse_c  = sum_T int_T L_c(u) max(0, n.u)/pi du                          (exact)
 *     specular_c = sum_T int_T D(u) L_c(u) du,   D the mapper's LTC lobe, amplitude 1 (D integrates to 1)
 *     rgb_c      = (1 - metallic) base_c diffuse_c + (F0_c fresnel_a + (1 - F0_c) fresnel_b) specular_c
 *     F0_c       = 0.04 (1 - metallic) + base_c metallic                         (docs/conventions.md, "BRDF")
 *
 * The view direction v points from the surface to the camera; n is the surface normal (both world frame,
 * any length). A point seen from below its surface (n.v <= 0) is black. Light triangles are one-sided
 * from the inside (ltcir/light.h).
 *
 * Memory: shading a point needs a scratch arena of
 * ltc_shade_scratch_bytes(n_triangles), rewound before return; a batch needs ltc_shade_batch_bytes. Every
 * number is exact (`ltcir budget` verifies it). Results are bitwise identical for any worker count.
 */
#ifndef LTCIR_SHADE_H
#define LTCIR_SHADE_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "integrate.h"
#include "light.h"
#include "mapper.h"
#include "port.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The material at one shading point: a glTF metallic-roughness sample (ltcir/mesh.h's ltc_material holds the
 * factors and textures these come from). */
typedef struct ltc_surface {
    float base_color[3]; /* linear, [0, 1] */
    float roughness;     /* glTF perceptual roughness, [0, 1] */
    float metallic;      /* [0, 1] */
} ltc_surface;

/* The two integrals before the material weights (see the header comment). */
typedef struct ltc_shade_terms {
    float diffuse[3];
    float specular[3];
    float fresnel_a, fresnel_b;
} ltc_shade_terms;

/* Scratch bytes of one point against n triangles (exact, as for ltc_light_mesh_bytes). */
size_t ltc_shade_scratch_bytes(size_t n);

/* Shade one point. `backend` is the SIMD back end for the triangle loop (query ltc_simd_best() once).
 * terms may be NULL. LTC_ERR_INVALID_ARG (NULL, material out of range), LTC_ERR_NOT_FINITE, LTC_ERR_DEGENERATE
 * (zero normal or view), LTC_ERR_NOMEM (scratch too small; the scratch arena is left as it was). */
ltc_status ltc_shade_point(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                           const float n[3], const float v[3], const ltc_surface *mat, ltc_arena *scratch,
                           float rgb[3], ltc_shade_terms *terms, ltc_error *err);

/* As ltc_shade_point, with each light triangle i weighted by visibility[i] / 255 in both integrals (the
 * fraction of it the point sees: self-shadowing, ltcir/scene.h); visibility holds mesh->triangle_count bytes,
 * or is NULL for the unshadowed point (then the result is ltc_shade_point's, bit for bit). */
ltc_status ltc_shade_point_visible(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                                   const float n[3], const float v[3], const ltc_surface *mat,
                                   const uint8_t *visibility, ltc_arena *scratch, float rgb[3],
                                   ltc_shade_terms *terms, ltc_error *err);

/* ---- derivatives with respect to the material (for an inverse-rendering optimiser) ---------------------
 *
 * With the terms fixed, rgb_c is a polynomial in the material: for c, j in {r, g, b},
 *     d rgb_c / d base_j    = [c = j] ((1 - m) diffuse_c + m (fresnel_a - fresnel_b) specular_c)
 *     d rgb_c / d metallic  = -base_c diffuse_c + (base_c - 0.04) (fresnel_a - fresnel_b) specular_c
 * and the roughness moves the terms themselves, through the mapper's lobe and Fresnel terms:
 *     d rgb_c / d roughness = (1 - m) base_c d diffuse_c + (F0_c d fresnel_a + (1 - F0_c) d fresnel_b) specular_c
 *                             + (F0_c fresnel_a + (1 - F0_c) fresnel_b) d specular_c
 * (d = d/d roughness; d diffuse = 0). The derivatives with respect to the light are those of a linear map: rgb
 * is linear in every triangle's gradation coefficients, and through ltc_light_gradation_basis (ltcir/light.h)
 * in the vertex radiances. */

/* terms as ltc_shade_point_visible computes them (the same validation, statuses and messages, prefixed "shade
 * point droughness"; the same visibility weighting: triangle i weighted by visibility[i] / 255 and skipped
 * when 0, visibility NULL for the unshadowed point) and d_terms = their derivatives with respect to
 * mat->roughness: d_terms->diffuse = 0, d_terms->specular = d/d roughness of the specular integrals (the mapper's
 * exact derivatives d lobe params / d roughness, ltc_mapper_eval, carried through ltc_lobe_from_params_tangent
 * and ltc_integrate_moments_tangent, ltcir/integrate.h), d_terms->fresnel_a/b = the mapper's. At a point seen
 * from below its surface both are zero. No scratch memory: a scalar loop over the triangles (its cost per
 * triangle against ltc_shade_point's SIMD batches: docs/integrate.md, "Derivatives"). terms->diffuse has
 * ltc_shade_point_visible's bits; terms->specular agrees with it to float rounding (measured within 4.5e-6
 * relative: the integrals are the scalar tangent code's, not the batch kernels'). The derivative is that of
 * the formulas, exact to float rounding
 * (continuous where a light triangle's vertex crosses the lobe's horizon; the branch taken at the clamp of a
 * triangle's |Phi|, ltcir/integrate.h). terms may be NULL. */
ltc_status ltc_shade_point_droughness(const ltc_mapper *mapper, const ltc_light_mesh *mesh, const float n[3],
                                      const float v[3], const ltc_surface *mat, const uint8_t *visibility,
                                      ltc_shade_terms *terms, ltc_shade_terms *d_terms, ltc_error *err);

/* From a point's terms t and their roughness derivatives dt_droughness (ltc_shade_point_droughness): rgb as
 * ltc_shade_point computes it from t (the same expression, the same bits) and the Jacobian
 *     d_rgb[j][c] = d rgb_c / d p_j,   p = (base_r, base_g, base_b, roughness, metallic)
 * of the formulas above. Pure arithmetic; nothing is written when a pointer is NULL. */
void ltc_shade_rgb_gradient(const ltc_shade_terms *t, const ltc_shade_terms *dt_droughness, const ltc_surface *mat,
                            float rgb[3], float d_rgb[5][3]);

/* A batch of points in structure-of-arrays form. */
typedef struct ltc_shade_points {
    size_t count;
    const float *normal[3];     /* surface normals */
    const float *view[3];       /* directions from the surface to the eye */
    const float *base_color[3];
    const float *roughness;
    const float *metallic;
    float *rgb[3];              /* outputs */
    const uint8_t *visibility;  /* NULL (unshadowed), or count rows of triangle_count bytes (ltc_shade_point_visible) */
} ltc_shade_points;

/* A batch kept as LTC_SHADE_POINT_ARRAYS float arrays of `count` entries, in this order: normal x y z, view
 * x y z, base colour r g b, roughness, metallic, output rgb r g b. */
#define LTC_SHADE_POINT_ARRAYS 14
/* Point *points at such arrays (visibility NULL). */
void ltc_shade_points_bind(ltc_shade_points *points, size_t count, float *const arrays[LTC_SHADE_POINT_ARRAYS]);

/* Points per task of ltc_shade_batch: the fixed partition (results do not depend on the worker count). */
#define LTC_SHADE_GRAIN 64u

/* Arena bytes of ltc_shade_batch for `points` points, n triangles and `workers` workers (the port's
 * worker count): one scratch per worker plus a status per task. Exact. */
size_t ltc_shade_batch_bytes(size_t points, size_t n, unsigned workers);

/* Shade every point through `port` (NULL: in order on this thread). Allocates ltc_shade_batch_bytes from
 * `arena` and releases it before returning. On a failing point, returns its status (the first failing
 * point in index order) with the point's index in the message; the other points are still shaded. */
ltc_status ltc_shade_batch(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                           const ltc_shade_points *points, const ltc_port *port, ltc_arena *arena,
                           ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_SHADE_H */
