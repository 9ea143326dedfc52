/* core/mlp.c -- the LTC mapper's MLP back end: scalar forward with the roughness tangent, the weights file
 * format (explicit little-endian byte and IEEE-754 bit decoding), the width check and CRC-32. See
 * include/ltcir/mlp.h (include/ltcir/mapper.h for the activations). */
#include <math.h>

#include "ltcir/mapper.h"
#include "mlp_internal.h"

#define HALF_PI_F 1.57079632679489662f

size_t ltc_mlp_param_count(const ltc_mlp *mlp)
{
    size_t n = 0;
    unsigned k;
    if (!mlp)
        return 0;
    for (k = 0; k < LTC_MLP_LAYERS; k++)
        n += (size_t)mlp->width[k] * mlp->width[k + 1] + mlp->width[k + 1];
    return n;
}

void ltc__mlp_eval(const ltc_mlp *mlp, float theta, float roughness, float out[7], float dout[7])
{
    float h[LTC_MLP_MAX_WIDTH], dh[LTC_MLP_MAX_WIDTH], z[LTC_MLP_MAX_WIDTH], dz[LTC_MLP_MAX_WIDTH];
    float o[LTC_MLP_OUTPUTS], dob[LTC_MLP_OUTPUTS], alpha, dalpha, e, de, s, ds, ip, sn, ic;
    unsigned k, i, j;
    h[0] = ltc__mlp_input0(theta);
    h[1] = 2.0f * roughness - 1.0f;
    dh[0] = 0.0f;
    dh[1] = 2.0f;
    for (k = 0; k < LTC_MLP_LAYERS; k++) {
        unsigned ni = mlp->width[k], no = mlp->width[k + 1];
        const float *w = mlp->w[k], *b = mlp->b[k];
        for (j = 0; j < no; j++) {
            float acc = b[j], dacc = 0.0f;
            if (dout) {
                for (i = 0; i < ni; i++) {
                    acc += w[j * ni + i] * h[i];
                    dacc += w[j * ni + i] * dh[i];
                }
            } else { /* values only: the same value arithmetic */
                for (i = 0; i < ni; i++)
                    acc += w[j * ni + i] * h[i];
            }
            z[j] = acc;
            dz[j] = dacc;
        }
        if (k + 1 < LTC_MLP_LAYERS) {
            for (j = 0; j < no; j++) {
                float r = 1.0f / sqrtf(1.0f + z[j] * z[j]);
                h[j] = z[j] * r;
                dh[j] = r * r * r * dz[j];
            }
        } else {
            for (j = 0; j < no; j++) {
                o[j] = z[j];
                dob[j] = dz[j];
            }
        }
    }
    alpha = roughness * roughness;
    dalpha = 2.0f * roughness;
    if (alpha < 1e-4f) {
        alpha = 1e-4f;
        dalpha = 0.0f;
    }
    sn = sinf(theta);
    ic = 1.0f / (cosf(theta) + 0.05f);
    out[0] = theta + alpha * sn * o[0];
    out[1] = 1.25f * ltc__act_s(o[1], &ds);
    e = ltc__act_e(o[2], &de);
    out[2] = alpha * e;
    if (dout)
        dout[2] = dalpha * e + alpha * de * dob[2];
    e = ltc__act_e(sn * o[3], &de);
    out[3] = out[2] * e; /* m22 = m11 E(sin theta o3): isotropic at normal incidence */
    if (dout)
        dout[3] = dout[2] * e + out[2] * de * sn * dob[3];
    out[4] = roughness * sn * o[4] * ic;
    /* the two logistics g = E / (1 + E) as E * (1 / (1 + E)), g' = E' (1 / (1 + E))^2 */
    e = ltc__act_e(o[5], &de);
    ip = 1.0f / (1.0f + e);
    out[5] = e * ip;
    if (dout)
        dout[5] = de * (ip * ip) * dob[5];
    e = ltc__act_e(o[6], &de);
    ip = 1.0f / (1.0f + e);
    s = e * ip;
    out[6] = out[5] * s;
    if (dout) {
        dout[0] = sn * (dalpha * o[0] + alpha * dob[0]);
        dout[1] = 1.25f * (ds * dob[1]);
        dout[4] = sn * (o[4] + roughness * dob[4]) * ic;
        dout[6] = dout[5] * s + out[5] * (de * (ip * ip) * dob[6]);
    }
}

/* ---- CRC-32 (reflected 0xEDB88320), bitwise: no table, no globals ---- */
uint32_t ltc_crc32(const void *buf, size_t size)
{
    const unsigned char *p = (const unsigned char *)buf;
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < size; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v & 0xFFu);
    p[1] = (unsigned char)((v >> 8) & 0xFFu);
    p[2] = (unsigned char)((v >> 16) & 0xFFu);
    p[3] = (unsigned char)((v >> 24) & 0xFFu);
}

static uint32_t get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* IEEE-754 binary32 bits of a finite float, computed arithmetically (host float layout never matters). */
static uint32_t float_bits(float x)
{
    uint32_t sign = 0, mant;
    int e;
    float m;
    if (x < 0.0f || (x == 0.0f && 1.0f / x < 0.0f)) {
        sign = 0x80000000u;
        x = -x;
    }
    if (x == 0.0f)
        return sign;
    m = frexpf(x, &e); /* x = m 2^e, m in [0.5, 1) */
    if (e > -125) {    /* normal: exponent field e + 126 */
        mant = (uint32_t)ldexpf(m, 24) - 0x800000u; /* 24 significant bits, drop the implicit one */
        return sign | ((uint32_t)(e + 126) << 23) | mant;
    }
    /* subnormal: value = mant * 2^-149 */
    mant = (uint32_t)ldexpf(x, 149);
    return sign | mant;
}

/* decode; returns 0 for Inf/NaN bit patterns */
static int bits_float(uint32_t b, float *out)
{
    uint32_t ex = (b >> 23) & 0xFFu, mant = b & 0x7FFFFFu;
    float v;
    if (ex == 0xFFu)
        return 0;
    if (ex == 0)
        v = ldexpf((float)mant, -149);
    else
        v = ldexpf((float)(mant | 0x800000u), (int)ex - 150);
    *out = (b & 0x80000000u) ? -v : v;
    return 1;
}

#define MLP_HEADER 44u

size_t ltc_mlp_file_bytes(const ltc_mlp *mlp)
{
    return MLP_HEADER + 4u * ltc_mlp_param_count(mlp) + 4u;
}

int ltc_mlp_widths_valid(const unsigned width[LTC_MLP_LAYERS + 1])
{
    unsigned k;
    if (!width || width[0] != LTC_MLP_INPUTS || width[LTC_MLP_LAYERS] != LTC_MLP_OUTPUTS)
        return 0;
    for (k = 1; k < LTC_MLP_LAYERS; k++)
        if (width[k] < 1 || width[k] > LTC_MLP_MAX_WIDTH)
            return 0;
    return 1;
}

ltc_status ltc__mlp_check_widths(const unsigned width[LTC_MLP_LAYERS + 1], ltc_status code, const char *who,
                                 ltc_error *err)
{
    unsigned k;
    if (ltc_mlp_widths_valid(width))
        return LTC_OK;
    if (width[0] != LTC_MLP_INPUTS || width[LTC_MLP_LAYERS] != LTC_MLP_OUTPUTS)
        return ltc_error_set(err, code, "%s: widths must start with %u and end with %u (got %u, %u)", who,
                             LTC_MLP_INPUTS, LTC_MLP_OUTPUTS, width[0], width[LTC_MLP_LAYERS]);
    for (k = 1; k < LTC_MLP_LAYERS && width[k] >= 1 && width[k] <= LTC_MLP_MAX_WIDTH; k++)
        ;
    return ltc_error_set(err, code, "%s: hidden width %u is %u, not in [1, %u]", who, k, width[k],
                         LTC_MLP_MAX_WIDTH);
}

ltc_status ltc_mlp_write(const ltc_mlp *mlp, void *buf, size_t size, size_t *written, ltc_error *err)
{
    unsigned char *p = (unsigned char *)buf;
    size_t need, off, np;
    unsigned k, i;
    ltc_status st;
    if (!mlp || !buf)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mlp_write: NULL %s", mlp ? "buffer" : "mlp");
    if ((st = ltc__mlp_check_widths(mlp->width, LTC_ERR_FORMAT, "ltc_mlp_write", err)) != LTC_OK)
        return st;
    need = ltc_mlp_file_bytes(mlp);
    if (size < need)
        return ltc_error_set(err, LTC_ERR_NOMEM, "ltc_mlp_write: buffer of %zu bytes, need %zu", size, need);
    np = ltc_mlp_param_count(mlp);
    p[0] = 'L'; p[1] = 'T'; p[2] = 'C'; p[3] = 'M'; p[4] = 'L'; p[5] = 'P'; p[6] = 'W'; p[7] = '1';
    put_u32(p + 8, LTC_MLP_FILE_VERSION);
    put_u32(p + 12, LTC_MLP_LAYERS);
    for (k = 0; k <= LTC_MLP_LAYERS; k++)
        put_u32(p + 16 + 4 * k, mlp->width[k]);
    put_u32(p + 40, (uint32_t)np);
    off = MLP_HEADER;
    for (k = 0; k < LTC_MLP_LAYERS; k++) {
        unsigned nw = mlp->width[k] * mlp->width[k + 1], nb = mlp->width[k + 1];
        for (i = 0; i < nw + nb; i++) {
            float x = i < nw ? mlp->w[k][i] : mlp->b[k][i - nw];
            if (!(x - x == 0.0f))
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_mlp_write: layer %u parameter %u not finite",
                                     k, i);
            put_u32(p + off, float_bits(x));
            off += 4;
        }
    }
    put_u32(p + off, ltc_crc32(p, off));
    if (written)
        *written = need;
    return LTC_OK;
}

size_t ltc_mlp_read_bytes(size_t size)
{
    /* at most (size / 4) floats, in 2 * LTC_MLP_LAYERS blocks each padded to LTC_ARENA_DEFAULT_ALIGN */
    return (size / 4u) * sizeof(float) + 2u * LTC_MLP_LAYERS * LTC_ARENA_DEFAULT_ALIGN;
}

ltc_status ltc_mlp_read(ltc_mlp *mlp, const void *buf, size_t size, ltc_arena *arena, ltc_error *err)
{
    const unsigned char *p = (const unsigned char *)buf;
    unsigned width[LTC_MLP_LAYERS + 1], k, i;
    uint32_t version, layers, np;
    size_t expect, off;
    ltc_mlp tmp;
    ltc_status st;
    ltc_arena_mark mark;
    if (!mlp || !buf || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mlp_read: NULL argument");
    if (size < MLP_HEADER + 4u)
        return ltc_error_set(err, LTC_ERR_FORMAT, "mlp file: %zu bytes, shorter than the %u-byte header", size,
                             MLP_HEADER + 4u);
    if (p[0] != 'L' || p[1] != 'T' || p[2] != 'C' || p[3] != 'M' || p[4] != 'L' || p[5] != 'P' || p[6] != 'W' ||
        p[7] != '1')
        return ltc_error_set(err, LTC_ERR_FORMAT, "mlp file: bad magic (expected LTCMLPW1)");
    version = get_u32(p + 8);
    if (version != LTC_MLP_FILE_VERSION)
        return ltc_error_set(err, LTC_ERR_VERSION, "mlp file: format version %lu, this build reads %lu",
                             (unsigned long)version, (unsigned long)LTC_MLP_FILE_VERSION);
    layers = get_u32(p + 12);
    if (layers != LTC_MLP_LAYERS)
        return ltc_error_set(err, LTC_ERR_FORMAT, "mlp file: %lu layers at offset 12, expected %u",
                             (unsigned long)layers,
                             (unsigned)LTC_MLP_LAYERS);
    for (k = 0; k <= LTC_MLP_LAYERS; k++) {
        uint32_t w = get_u32(p + 16 + 4 * k);
        width[k] = w > 4096u ? 4096u : (unsigned)w;
    }
    if ((st = ltc__mlp_check_widths(width, LTC_ERR_FORMAT, "ltc_mlp_read", err)) != LTC_OK)
        return st;
    for (k = 0; k <= LTC_MLP_LAYERS; k++)
        tmp.width[k] = width[k];
    np = get_u32(p + 40);
    if ((size_t)np != ltc_mlp_param_count(&tmp))
        return ltc_error_set(err, LTC_ERR_FORMAT, "mlp file: parameter count %lu at offset 40, widths imply %zu",
                             (unsigned long)np, ltc_mlp_param_count(&tmp));
    expect = MLP_HEADER + 4u * (size_t)np + 4u;
    if (size != expect)
        return ltc_error_set(err, LTC_ERR_FORMAT, "mlp file: %zu bytes, expected %zu", size, expect);
    if (ltc_crc32(p, expect - 4u) != get_u32(p + expect - 4u))
        return ltc_error_set(err, LTC_ERR_CHECKSUM, "mlp file: CRC-32 mismatch (stored %lx, computed %lx)",
                             (unsigned long)get_u32(p + expect - 4u), (unsigned long)ltc_crc32(p, expect - 4u));
    mark = ltc_arena_save(arena);
    off = MLP_HEADER;
    for (k = 0; k < LTC_MLP_LAYERS; k++) {
        size_t nw = (size_t)width[k] * width[k + 1], nb = width[k + 1];
        float *w, *b;
        if ((st = ltc_arena_alloc_array(arena, nw, sizeof(float), 0, (void **)&w)) != LTC_OK ||
            (st = ltc_arena_alloc_array(arena, nb, sizeof(float), 0, (void **)&b)) != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            return ltc_error_set(err, LTC_ERR_NOMEM, "ltc_mlp_read: arena too small for layer %u", k);
        }
        for (i = 0; i < nw + nb; i++, off += 4) {
            float x;
            if (!bits_float(get_u32(p + off), &x)) {
                ltc_arena_rewind(arena, mark);
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "mlp file: parameter at offset %zu not finite", off);
            }
            if (i < nw)
                w[i] = x;
            else
                b[i - nw] = x;
        }
        tmp.w[k] = w;
        tmp.b[k] = b;
    }
    *mlp = tmp;
    return LTC_OK;
}
