/* plugins/jpeg/exif.c -- the exposure fields of an EXIF (TIFF) structure, every offset checked against its
 * bytes. Written for ltcir (TIFF 6.0 / EXIF 2.32 layouts); only IFD0 and the Exif IFD are read. */
#include <stdint.h>
#include <string.h>

#include "ltcir/plugin_jpeg.h"

typedef struct tiff {
    const uint8_t *p;
    size_t n;
    int big; /* "MM": big-endian */
} tiff;

static uint32_t rd16(const tiff *t, size_t o)
{
    return t->big ? (uint32_t)t->p[o] << 8 | t->p[o + 1] : (uint32_t)t->p[o + 1] << 8 | t->p[o];
}

static uint32_t rd32(const tiff *t, size_t o)
{
    return t->big ? (uint32_t)t->p[o] << 24 | (uint32_t)t->p[o + 1] << 16 | (uint32_t)t->p[o + 2] << 8 | t->p[o + 3]
                  : (uint32_t)t->p[o + 3] << 24 | (uint32_t)t->p[o + 2] << 16 | (uint32_t)t->p[o + 1] << 8 | t->p[o];
}

static uint32_t type_size(uint32_t type)
{
    switch (type) {
    case 1: case 2: case 6: case 7: return 1; /* BYTE ASCII SBYTE UNDEFINED */
    case 3: case 8: return 2;                 /* SHORT SSHORT */
    case 4: case 9: case 11: return 4;        /* LONG SLONG FLOAT */
    case 5: case 10: case 12: return 8;       /* RATIONAL SRATIONAL DOUBLE */
    default: return 0;
    }
}

/* The first value of an entry as a number: SHORT / LONG as integers, RATIONAL as a quotient. 0 when the type
 * is not one of those, the value lies outside the structure or a rational's denominator is 0. */
static int entry_value(const tiff *t, size_t e, double *out, ltc_error *err)
{
    uint32_t type = rd16(t, e + 2), count = rd32(t, e + 4), size = type_size(type);
    uint64_t bytes = (uint64_t)count * size, off = e + 8;
    (void)err;
    if (size == 0 || count == 0)
        return 0;
    if (bytes > 4) {
        off = rd32(t, e + 8);
        if (off + bytes > t->n)
            return -1;
    }
    if (type == 3) {
        *out = rd16(t, (size_t)off);
    } else if (type == 4) {
        *out = rd32(t, (size_t)off);
    } else if (type == 5) {
        uint32_t num = rd32(t, (size_t)off), den = rd32(t, (size_t)off + 4);
        if (den == 0)
            return 0;
        *out = (double)num / (double)den;
    } else {
        return 0;
    }
    return 1;
}

/* Walk one IFD at `off`: the tags of interest into out, the Exif IFD pointer into *exif_ifd (0: none). */
static ltc_status read_ifd(const tiff *t, uint32_t off, int exif_ifd_level, ltc_exif *out, uint32_t *exif_ifd,
                           ltc_error *err)
{
    uint32_t count, i;
    double iso_extended = 0.0;
    if ((uint64_t)off + 2 > t->n)
        return ltc_error_set(err, LTC_ERR_FORMAT, "exif: IFD offset %lu outside the %zu-byte block", (unsigned long)off,
                             t->n);
    count = rd16(t, off);
    if ((uint64_t)off + 2 + (uint64_t)count * 12 > t->n)
        return ltc_error_set(err, LTC_ERR_FORMAT, "exif: IFD at %lu with %lu entries leaves the %zu-byte block",
                             (unsigned long)off, (unsigned long)count, t->n);
    for (i = 0; i < count; i++) {
        size_t e = (size_t)off + 2 + (size_t)i * 12;
        uint32_t tag = rd16(t, e);
        double v = 0.0;
        int r;
        if (!exif_ifd_level && tag == 0x8769) { /* ExifIFDPointer */
            if (rd16(t, e + 2) != 4 && rd16(t, e + 2) != 13)
                continue;
            *exif_ifd = rd32(t, e + 8);
            continue;
        }
        if (tag != 0x0112 && tag != 0x829a && tag != 0x829d && tag != 0x8827 && tag != 0xa403 && tag != 0x8832)
            continue;
        r = entry_value(t, e, &v, err);
        if (r < 0)
            return ltc_error_set(err, LTC_ERR_FORMAT, "exif: tag 0x%04lx at %zu points outside the %zu-byte block",
                                 (unsigned long)tag, e, t->n);
        if (r == 0 || !(v >= 0.0 && v < 1e9))
            continue;
        if (tag == 0x0112 && !exif_ifd_level && v >= 1 && v <= 8) {
            out->orientation = (uint32_t)v;
            out->present |= LTC_EXIF_ORIENTATION;
        } else if (tag == 0x829a && exif_ifd_level && v > 0) {
            out->exposure_time = (float)v;
            out->present |= LTC_EXIF_EXPOSURE_TIME;
        } else if (tag == 0x829d && exif_ifd_level && v > 0) {
            out->f_number = (float)v;
            out->present |= LTC_EXIF_F_NUMBER;
        } else if (tag == 0x8827 && exif_ifd_level && v > 0) {
            out->iso = (float)v;
            out->present |= LTC_EXIF_ISO;
        } else if (tag == 0x8832 && exif_ifd_level && v > 0) { /* RecommendedExposureIndex, for ISO >= 65535 */
            iso_extended = v;
        } else if (tag == 0xa403 && exif_ifd_level && v <= 1) {
            out->white_balance = (uint32_t)v;
            out->present |= LTC_EXIF_WHITE_BALANCE;
        }
    }
    if (iso_extended > 0.0 && (!(out->present & LTC_EXIF_ISO) || out->iso >= 65535.0f)) {
        out->iso = (float)iso_extended;
        out->present |= LTC_EXIF_ISO;
    }
    return LTC_OK;
}

ltc_status ltc_exif_parse(const void *data, size_t n, ltc_exif *out, ltc_error *err)
{
    tiff t;
    uint32_t ifd0, exif_ifd = 0;
    ltc_status s;
    if (!out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "exif: NULL output");
    memset(out, 0, sizeof *out);
    if (!data || n < 8)
        return ltc_error_set(err, LTC_ERR_FORMAT, "exif: %zu bytes, too short for a TIFF header", n);
    t.p = (const uint8_t *)data;
    t.n = n;
    if (t.p[0] == 'I' && t.p[1] == 'I')
        t.big = 0;
    else if (t.p[0] == 'M' && t.p[1] == 'M')
        t.big = 1;
    else
        return ltc_error_set(err, LTC_ERR_FORMAT, "exif: no TIFF byte-order mark (II / MM)");
    if (rd16(&t, 2) != 42)
        return ltc_error_set(err, LTC_ERR_FORMAT, "exif: TIFF magic is %lu, not 42", (unsigned long)rd16(&t, 2));
    ifd0 = rd32(&t, 4);
    if ((s = read_ifd(&t, ifd0, 0, out, &exif_ifd, err)) != LTC_OK)
        return s;
    if (exif_ifd && (s = read_ifd(&t, exif_ifd, 1, out, &exif_ifd, err)) != LTC_OK)
        return s;
    return LTC_OK;
}
