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

/* Round to an integer, ties to even (as printf rounds an exactly representable half). */
static double round_even(double r)
{
    double f = floor(r), d = r - f;
    if (d > 0.5 || (d == 0.5 && fmod(f, 2.0) != 0.0))
        f += 1.0;
    return f;
}

/* Fixed notation with `prec` digits after the point; |v| < 1e18 assumed by the caller. */
static void put_fixed(fmt_out *o, double v, int prec)
{
    double scale = 1.0, ip, fp;
    uintmax_t i, f;
    int k;
    for (k = 0; k < prec; k++)
        scale *= 10.0;
    fp = modf(v, &ip);
    i = (uintmax_t)ip;
    f = (uintmax_t)round_even(fp * scale);
    if ((double)f >= scale) { /* rounding carried into the integer part */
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
static void split_exp(double v, int prec, double *m, int *e)
{
    double s = pow(10.0, prec), r;
    *e = (int)floor(log10(v));
    *m = v / pow(10.0, *e);
    r = round_even(*m * s) / s;
    if (r >= 10.0) {
        *e += 1;
        *m = v / pow(10.0, *e);
    } else if (r < 1.0) {
        *e -= 1;
        *m = v / pow(10.0, *e);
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

static void put_float(fmt_out *o, double v, char conv, int prec)
{
    double m = 0.0;
    int e = 0;
    if (v != v) {
        put_s(o, "nan");
        return;
    }
    if (v < 0.0 || (v == 0.0 && 1.0 / v < 0.0)) {
        put_c(o, '-');
        v = -v;
    }
    if (v > 1.7976931348623157e308) {
        put_s(o, "inf");
        return;
    }
    if (prec < 0)
        prec = 6;
    if (prec > 17)
        prec = 17;
    if (conv == 'f' && v < 1e18) {
        put_fixed(o, v, prec);
    } else if (conv != 'g') { /* %e, or %f too large for fixed notation */
        if (v != 0.0)
            split_exp(v, prec, &m, &e);
        put_fixed(o, m, prec);
        put_exponent(o, e);
    } else {
        int p = prec ? prec : 1;
        size_t from = o->len;
        if (v != 0.0)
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
        case 'f': put_float(&o, va_arg(ap, double), *fmt, prec); break;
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
