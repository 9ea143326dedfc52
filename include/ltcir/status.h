/* ltcir/status.h -- the one status enum and the caller-owned error detail.
 *
 * Every ltcir function that can fail returns an ltc_status. Functions that can say more about a failure
 * take an optional `ltc_error *err` (may be NULL) and fill it with the status and a short message naming
 * the offending field, index or file offset. There is no global error state: two threads with two error
 * structs never see each other's messages.
 */
#ifndef LTCIR_STATUS_H
#define LTCIR_STATUS_H

#include <stddef.h>
#include "ltcir/config.h" /* the build's choices (LTC_CORE_DOUBLE, ...): every header that includes this sees them */

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ltc_status {
    LTC_OK = 0,
    LTC_ERR_INVALID_ARG,   /* a NULL pointer, a size of zero, a value out of its documented range */
    LTC_ERR_NOMEM,         /* the caller's arena (or buffer) is too small; the arena stays usable */
    LTC_ERR_NOT_FINITE,    /* a NaN or an infinity where a finite number is required */
    LTC_ERR_DEGENERATE,    /* geometry with no extent: zero-length vector, zero-area triangle, singular matrix */
    LTC_ERR_FORMAT,        /* a malformed, truncated or inconsistent file or buffer */
    LTC_ERR_UNSUPPORTED,   /* well-formed input using a feature this build does not implement */
    LTC_ERR_LIMIT,         /* input exceeds a configured cap (image size, vertex count, ...) */
    LTC_ERR_IO,            /* an I/O callback or the operating system reported a failure */
    LTC_ERR_VERSION,       /* a vtable, file or weight format of a version this build does not know */
    LTC_ERR_CHECKSUM,      /* stored and computed checksums differ */
    LTC_ERR_STATE,         /* the object is in the wrong state for this call (not started, busy, ...) */
    LTC_ERR_PORT,          /* the threading port failed (could not start a worker, ...) */
    LTC_ERR_INTERNAL,      /* a broken invariant inside ltcir: please report it */
    LTC_STATUS_COUNT       /* number of statuses; not a status */
} ltc_status;

/* A static, human-readable name for a status ("ok", "arena too small", ...). Never NULL; unknown values
 * give "unknown status". */
const char *ltc_status_str(ltc_status status);

#define LTC_ERROR_MESSAGE_MAX 256

/* Caller-owned error detail. Zero-initialise it (or call ltc_error_clear); ltcir writes `status` and a
 * NUL-terminated `message` (truncated to fit) when a call fails, and leaves it untouched on success. */
typedef struct ltc_error {
    ltc_status status;
    char message[LTC_ERROR_MESSAGE_MAX];
} ltc_error;

void ltc_error_clear(ltc_error *err);

/* Record a failure in `err` (which may be NULL) and return `status`, so that a failing path can read
 * `return ltc_error_set(err, LTC_ERR_FORMAT, "accessor %u: count %zu exceeds buffer", i, n);`.
 * The format is a small printf subset implemented without stdio: %s %c %d %i %u %ld %lu %zu %x %p %g %e %f
 * (with optional precision, e.g. %.3g) and %%. Unknown conversions are copied literally. Floating-point
 * conversions compute in double, or in float when core is built without its double paths
 * (LTC_CORE_DOUBLE=OFF; then at most 9 significant digits). */
ltc_status ltc_error_set(ltc_error *err, ltc_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* The formatter behind ltc_error_set, for plugins and tools that must format without stdio (e.g. on a
 * bare-metal target). Writes at most `size` bytes including the NUL; returns the number of characters the
 * full result has (like snprintf), so a result >= size means it was truncated. */
size_t ltc_format(char *buf, size_t size, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_STATUS_H */
