/* core/status.c -- status names, the caller-owned error detail and a small printf subset without stdio. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>

#include "ltcir/status.h"
#include "internal.h"

const char *ltc_status_str(ltc_status status)
{
    switch (status) {
    case LTC_OK: return "ok";
    case LTC_ERR_INVALID_ARG: return "invalid argument";
    case LTC_ERR_NOMEM: return "arena too small";
    case LTC_ERR_NOT_FINITE: return "value is NaN or infinite";
    case LTC_ERR_DEGENERATE: return "degenerate geometry";
    case LTC_ERR_FORMAT: return "malformed input";
    case LTC_ERR_UNSUPPORTED: return "unsupported feature";
    case LTC_ERR_LIMIT: return "input exceeds a configured limit";
    case LTC_ERR_IO: return "I/O error";
    case LTC_ERR_VERSION: return "unknown version";
    case LTC_ERR_CHECKSUM: return "checksum mismatch";
    case LTC_ERR_STATE: return "object in the wrong state for this call";
    case LTC_ERR_PORT: return "threading port failure";
    case LTC_ERR_INTERNAL: return "internal error";
    case LTC_STATUS_COUNT: break;
    }
    return "unknown status";
}

void ltc_error_clear(ltc_error *err)
{
    if (err) {
        err->status = LTC_OK;
        err->message[0] = '\0';
    }
}

ltc_status ltc__verror(ltc_error *err, ltc_status status, const char *fmt, va_list ap)
{
    if (err) {
        err->status = status;
        if (fmt)
            ltc__vformat(err->message, sizeof err->message, fmt, ap);
        else
            ltc_format(err->message, sizeof err->message, "%s", ltc_status_str(status));
    }
    return status;
}

ltc_status ltc_error_set(ltc_error *err, ltc_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    status = ltc__verror(err, status, fmt, ap);
    va_end(ap);
    return status;
}

size_t ltc_format(char *buf, size_t size, const char *fmt, ...)
{
    va_list ap;
    size_t n;
    va_start(ap, fmt);
    n = ltc__vformat(buf, size, fmt, ap);
    va_end(ap);
    return n;
}

/* ---- the formatter ------------------------------------------------------------------------------ */

typedef struct fmt_out {
    char *buf;
    size_t size;
    size_t len; /* characters of the full result */
} fmt_out;

static void put_c(fmt_out *o, char c)
{
    if (o->size && o->len + 1 < o->size)
        o->buf[o->len] = c;
    o->len++;
}

static void put_s(fmt_out *o, const char *s)
{
    if (!s)
        s = "(null)";
    while (*s)
        put_c(o, *s++);
}

static void put_u(fmt_out *o, uintmax_t v, unsigned base, int min_digits)
{
    char tmp[64];
    int n = 0;
    do {
        unsigned d = (unsigned)(v % base);
        tmp[n++] = (char)(d < 10 ? '0' + d : 'a' + d - 10);
        v /= base;
    } while (v && n < (int)sizeof tmp);
    while (n < min_digits && n < (int)sizeof tmp)
        tmp[n++] = '0';
    while (n)
        put_c(o, tmp[--n]);
}

static void put_i(fmt_out *o, intmax_t v)
{
    if (v < 0) {
        put_c(o, '-');
        put_u(o, (uintmax_t)(-(v + 1)) + 1u, 10, 1);
    } else {
        put_u(o, (uintmax_t)v, 10, 1);
    }
}

/* The formatter's arithmetic: double where core has its double paths, float (and float libm) where it
 * does not (LTC_CORE_DOUBLE off, for single-precision FPUs: %g then prints at most 9 digits and values
 * beyond float's range as inf). */
#ifdef LTC_CORE_DOUBLE
typedef double fmt_real;
#  define R_LIT(x) x
#  define R_FLOOR floor
#  define R_FMOD fmod
#  define R_MODF modf
#  define R_POW pow
#  define R_LOG10 log10
#  define R_MAX 1.7976931348623157e308
#  define R_PREC_MAX 17
#else
typedef float fmt_real;
#  define R_LIT(x) x##f
#  define R_FLOOR floorf
#  define R_FMOD fmodf
#  define R_MODF modff
#  define R_POW powf
#  define R_LOG10 log10f
#  define R_MAX 3.40282347e38f
#  define R_PREC_MAX 9
#endif

/* Round to an integer, ties to even (as printf rounds an exactly representable half). */
static fmt_real round_even(fmt_real r)
{
    fmt_real f = R_FLOOR(r), d = r - f;
    if (d > R_LIT(0.5) || (d == R_LIT(0.5) && R_FMOD(f, R_LIT(2.0)) != R_LIT(0.0)))
        f += R_LIT(1.0);
    return f;
}

/* Fixed notation with `prec` digits after the point; |v| < 1e18 assumed by the caller. */
static void put_fixed(fmt_out *o, fmt_real v, int prec)
{
    fmt_real scale = R_LIT(1.0), ip, fp;
    uintmax_t i, f;
    int k;
    for (k = 0; k < prec; k++)
        scale *= R_LIT(10.0);
    fp = R_MODF(v, &ip);
    i = (uintmax_t)ip;
    f = (uintmax_t)round_even(fp * scale);
    if ((fmt_real)f >= scale) { /* rounding carried into the integer part */
        i++;
        f = 0;
    }
    put_u(o, i, 10, 1);
    if (prec > 0) {
        put_c(o, '.');
        put_u(o, f, 10, prec);
    }
}

/* v = m * 10^e with 1 <= m < 10 after rounding m to `prec` digits after the point (v > 0). */
static void split_exp(fmt_real v, int prec, fmt_real *m, int *e)
{
    fmt_real s = R_POW(R_LIT(10.0), (fmt_real)prec), r;
    *e = (int)R_FLOOR(R_LOG10(v));
    *m = v / R_POW(R_LIT(10.0), (fmt_real)*e);
    r = round_even(*m * s) / s;
    if (r >= R_LIT(10.0)) {
        *e += 1;
        *m = v / R_POW(R_LIT(10.0), (fmt_real)*e);
    } else if (r < R_LIT(1.0)) {
        *e -= 1;
        *m = v / R_POW(R_LIT(10.0), (fmt_real)*e);
    }
}

static void put_exponent(fmt_out *o, int e)
{
    put_c(o, 'e');
    put_c(o, e < 0 ? '-' : '+');
    put_u(o, (uintmax_t)(e < 0 ? -e : e), 10, 2);
}

/* Strip trailing zeros (and a trailing point) written since `from`, when nothing was truncated. */
static void strip_zeros(fmt_out *o, size_t from)
{
    size_t dot = (size_t)-1, i, end = o->len;
    if (!o->size || end + 1 > o->size)
        return;
    for (i = from; i < end; i++)
        if (o->buf[i] == '.')
            dot = i;
    if (dot == (size_t)-1)
        return;
    while (end > dot + 1 && o->buf[end - 1] == '0')
        end--;
    if (end == dot + 1)
        end = dot;
    o->len = end;
}

static void put_float(fmt_out *o, fmt_real v, char conv, int prec)
{
    fmt_real m = R_LIT(0.0);
    int e = 0;
    if (v != v) {
        put_s(o, "nan");
        return;
    }
    if (v < R_LIT(0.0) || (v == R_LIT(0.0) && R_LIT(1.0) / v < R_LIT(0.0))) {
        put_c(o, '-');
        v = -v;
    }
    if (v > R_MAX) {
        put_s(o, "inf");
        return;
    }
    if (prec < 0)
        prec = 6;
    if (prec > R_PREC_MAX)
        prec = R_PREC_MAX;
    if (conv == 'f' && v < R_LIT(1e18)) {
        put_fixed(o, v, prec);
    } else if (conv != 'g') { /* %e, or %f too large for fixed notation */
        if (v != R_LIT(0.0))
            split_exp(v, prec, &m, &e);
        put_fixed(o, m, prec);
        put_exponent(o, e);
    } else {
        int p = prec ? prec : 1;
        size_t from = o->len;
        if (v != R_LIT(0.0))
            split_exp(v, p - 1, &m, &e);
        if (e < -4 || e >= p) {
            put_fixed(o, m, p - 1);
            strip_zeros(o, from);
            put_exponent(o, e);
        } else {
            put_fixed(o, v, p - 1 - e);
            strip_zeros(o, from);
        }
    }
}

size_t ltc__vformat(char *buf, size_t size, const char *fmt, va_list ap)
{
    fmt_out o;
    o.buf = buf;
    o.size = buf ? size : 0;
    o.len = 0;
    if (!fmt)
        fmt = "";
    while (*fmt) {
        const char *start = fmt;
        int prec = -1;
        char lenmod = 0;
        if (*fmt != '%') {
            put_c(&o, *fmt++);
            continue;
        }
        fmt++;
        if (*fmt == '.') {
            fmt++;
            prec = 0;
            while (*fmt >= '0' && *fmt <= '9')
                prec = prec * 10 + (*fmt++ - '0');
        }
        if (*fmt == 'l' || *fmt == 'z') {
            lenmod = *fmt++;
            if (lenmod == 'l' && *fmt == 'l') {
                lenmod = 'L';
                fmt++;
            }
        }
        switch (*fmt) {
        case '%': put_c(&o, '%'); break;
        case 'c': put_c(&o, (char)va_arg(ap, int)); break;
        case 's': put_s(&o, va_arg(ap, const char *)); break;
        case 'd':
        case 'i':
            if (lenmod == 'l') put_i(&o, va_arg(ap, long));
            else if (lenmod == 'L') put_i(&o, va_arg(ap, long long));
            else if (lenmod == 'z') put_i(&o, (intmax_t)va_arg(ap, size_t));
            else put_i(&o, va_arg(ap, int));
            break;
        case 'u':
        case 'x': {
            unsigned base = *fmt == 'x' ? 16u : 10u;
            if (lenmod == 'l') put_u(&o, va_arg(ap, unsigned long), base, 1);
            else if (lenmod == 'L') put_u(&o, va_arg(ap, unsigned long long), base, 1);
            else if (lenmod == 'z') put_u(&o, va_arg(ap, size_t), base, 1);
            else put_u(&o, va_arg(ap, unsigned), base, 1);
            break;
        }
        case 'p':
            put_s(&o, "0x");
            put_u(&o, (uintmax_t)(uintptr_t)va_arg(ap, void *), 16, 1);
            break;
        case 'g':
        case 'e':
        case 'f': put_float(&o, (fmt_real)va_arg(ap, double), *fmt, prec); break;
        case '\0':
            fmt--; /* a lone '%' at the end: copy it */
            /* fall through */
        default:
            while (start <= fmt)
                put_c(&o, *start++);
            break;
        }
        fmt++;
    }
    if (o.size)
        o.buf[o.len < o.size ? o.len : o.size - 1] = '\0';
    return o.len;
}
