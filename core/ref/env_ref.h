/* core/ref/env_ref.h -- internal: double-precision shading references under an equirectangular environment map,
 * for `ltcir light-fit` (the rendered error of a fitted light). Not installed; compiled only with
 * LTC_CORE_DOUBLE (the sources in core/ref/).
 *
 * The map is taken as piecewise-constant pixel radiance (as ltcir/light_fit.h fits it): direction l sees the
 * pixel that contains it. Nothing here uses a light mesh or an LTC:
 *   diffuse   sum over pixels of L_p max(0, n.u_p) Omega_p / pi, u_p the pixel centre (the midpoint rule of
 *             each pixel's clipped cosine: O(h^2) from the integral of the piecewise-constant map);
 *   specular  int f(v, l) L(l) dl with the GGX lobe of ltcir/ggx.h (double), Fresnel 1 (metallic 1, base 1),
 *             by multiple importance sampling with the balance heuristic: `samples` stratified, jittered VNDF
 *             samples of the lobe plus `samples` stratified samples of the map (a pixel with probability
 *             proportional to its mean RGB times its solid angle, uniform in solid angle inside it). The
 *             first handles narrow lobes, the second small bright sources (a sun of a few pixels); jitter and
 *             the strata come from a splitmix64 stream seeded by (seed, point, roughness): deterministic.
 */
#ifndef LTC_CORE_REF_ENV_REF_H
#define LTC_CORE_REF_ENV_REF_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/arena.h"
#include "ltcir/image.h"
#include "ltcir/port.h"
#include "ltcir/status.h"

typedef struct ltc__ref_env {
    const ltc_image *map;
    uint32_t W, H;
    double *lo;      /* per pixel: L_p Omega_p (RGB), for the diffuse sum */
    double *cdf;     /* W H + 1: the light-sampling distribution, cdf[W H] = 1 */
    double *se, *ce; /* per row: sin, cos of the centre's elevation */
    double *zt;      /* H + 1: sin of the rows' edges, zt[0] = 1 */
    double *cp, *sp; /* per column: cos, sin of the centre's azimuth */
    double total;    /* sum_p mean(L_p) Omega_p (0: no light sampling) */
} ltc__ref_env;

/* Arena bytes of ltc__ref_env_init for a width x height map (exact). */
size_t ltc__ref_env_bytes(uint32_t width, uint32_t height);
/* Tables of `map` (which must pass ltc_equirect_check and outlive env). LTC_ERR_NOMEM leaves nothing. */
ltc_status ltc__ref_env_init(ltc__ref_env *env, const ltc_image *map, ltc_arena *arena, ltc_error *err);

void ltc__ref_env_diffuse(const ltc__ref_env *env, const double n[3], double rgb[3]);
/* v: the direction to the eye (v.n > 0, else 0). */
void ltc__ref_env_specular(const ltc__ref_env *env, const double n[3], const double v[3], double roughness,
                           unsigned samples, uint64_t seed, double rgb[3]);

/* Both for `count` points (unit normals and views, 3 floats each) through the port: diffuse[3 i + c] and, for
 * every roughness r of `roughness[0 .. n_rough)`, specular[(i n_rough + r) 3 + c]. */
ltc_status ltc__ref_env_shade(const ltc__ref_env *env, size_t count, const float *normal, const float *view,
                              const float *roughness, unsigned n_rough, unsigned samples, uint64_t seed,
                              const ltc_port *port, double *diffuse, double *specular);

#endif
