/* ltcir/shade.h -- shading points of a glTF metallic-roughness surface under a gradation light mesh.
 *
 * A light mesh (ltcir/light.h) is a set of spherical triangles around the shading point (an environment:
 * directions, not positions) with linearly varying RGB radiance. Each point is shaded in
 * closed form: the diffuse part exactly (clipped-cosine moments), the specular part with the LTC lobe the
 * mapper gives for (incidence angle, roughness) and the gradation-specular approximation of integrate.h,
 * giving the light integrals of ltcir/brdf.h, which combines them with the material:
 *
 *     diffuse_c  = sum_T int_T L_c(u) max(0, n.u)/pi du                          (exact; glTF's Lambert)
 *                  or the albedo times sum_T int_T D_d(u) L_c(u) du, D_d the LTC of the mapper's diffuse lobe
 *                  (ltc_mapper_eval_diffuse: a model such as Principled's Burley, ltc_mapper_set_brdf)
 *     specular_c = sum_T int_T D(u) L_c(u) du,   D the mapper's LTC lobe, amplitude 1 (D integrates to 1)
 *     rgb_c      = kd_c diffuse_c + ks_c specular_c                              (ltc_brdf_rgb)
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
#include "brdf.h"
#include "integrate.h"
#include "light.h"
#include "mapper.h"
#include "port.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Scratch bytes of one point against n triangles (exact, as for ltc_light_mesh_bytes). */
size_t ltc_shade_scratch_bytes(size_t n);

/* Shade one point. `backend` is the SIMD back end for the triangle loop (query ltc_simd_best() once).
 * terms may be NULL. LTC_ERR_INVALID_ARG (NULL, material out of range), LTC_ERR_NOT_FINITE, LTC_ERR_DEGENERATE
 * (zero normal or view), LTC_ERR_NOMEM (scratch too small; the scratch arena is left as it was). */
ltc_status ltc_shade_point(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                           const float n[3], const float v[3], const ltc_surface *mat, ltc_arena *scratch,
                           float rgb[3], ltc_brdf_terms *terms, ltc_error *err);

/* As ltc_shade_point, with each light triangle i weighted by visibility[i] / 255 in both integrals (the
 * fraction of it the point sees: self-shadowing, ltcir/scene.h); visibility holds mesh->triangle_count bytes,
 * or is NULL for the unshadowed point (then the result is ltc_shade_point's, bit for bit). */
ltc_status ltc_shade_point_visible(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                                   const float n[3], const float v[3], const ltc_surface *mat,
                                   const uint8_t *visibility, ltc_arena *scratch, float rgb[3],
                                   ltc_brdf_terms *terms, ltc_error *err);

/* As ltc_shade_point_visible, and where a light triangle is blocked, the blocking surface's radiance instead of
 * the light's (one bounce of interreflection): occluder holds 3 floats per light triangle, the mean radiance
 * toward the point of what blocks it (ltc_visibility's hit_mean of per-vertex radiance, ltcir/render.h), and
 * triangle i adds (1 - visibility[i] / 255) x occluder_i x its lobes' integral of a constant radiance (both
 * terms, so the bounce is shaded by the material like the light). occluder NULL: ltc_shade_point_visible's bits;
 * visibility must be given with it. */
ltc_status ltc_shade_point_occluded(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                                    const float n[3], const float v[3], const ltc_surface *mat,
                                    const uint8_t *visibility, const float *occluder, ltc_arena *scratch,
                                    float rgb[3], ltc_brdf_terms *terms, ltc_error *err);

/* ---- derivatives with respect to the material (for an inverse-rendering optimiser) ---------------------
 *
 * With the terms fixed, rgb is a polynomial in base colour and metallic (ltc_brdf_rgb_gradient, ltcir/brdf.h);
 * the roughness moves the terms themselves, through the mapper's lobe and Fresnel terms (below; the diffuse
 * term does not depend on it). The derivatives with respect to the light are those of a linear map: rgb is
 * linear in every triangle's gradation coefficients, and through ltc_light_gradation_basis (ltcir/light.h) in
 * the vertex radiances. */

/* terms as ltc_shade_point_visible computes them (the same validation, statuses and messages, prefixed "shade
 * point droughness"; the same visibility weighting: triangle i weighted by visibility[i] / 255 and skipped
 * when 0, visibility NULL for the unshadowed point) and d_terms = their derivatives with respect to
 * mat->roughness: d_terms->diffuse = 0 for glTF's clipped cosine (for a model whose diffuse lobe moves, the
 * derivative of its albedo times its integral, carried like the specular's), d_terms->specular = d/d roughness of
 * the specular integrals (the mapper's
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
                                      ltc_brdf_terms *terms, ltc_brdf_terms *d_terms, ltc_error *err);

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
    const float *occluder;      /* NULL, or (with visibility) count rows of triangle_count x 3 floats: the blocking
                                   surfaces' radiance (ltc_shade_point_occluded) */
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
