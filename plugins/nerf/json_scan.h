/* plugins/nerf/json_scan.h -- a strict JSON (RFC 8259) scanner over a text in memory that materialises
 * nothing: the reader walks objects and arrays member by member, decodes the numbers and strings it keeps and
 * skips (validating) everything else, so its memory is what the caller keeps, whatever the document holds.
 * Not installed; static functions for plugins/nerf. Nesting is limited to JS_MAX_DEPTH. */
#ifndef LTC_JSON_SCAN_H
#define LTC_JSON_SCAN_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/status.h"

#define JS_MAX_DEPTH 1000
#define JS_KEY_MAX 64 /* longer keys are matched as no key of ours */

typedef struct js {
    const char *begin, *p, *end;
    ltc_error *err;
    const char *what; /* "nerf", for messages */
} js;

static ltc_status js_fail(js *j, const char *why)
{
    return ltc_error_set(j->err, LTC_ERR_FORMAT, "%s: JSON %s at byte %ld", j->what, why, (long)(j->p - j->begin));
}

static void js_ws(js *j)
{
    while (j->p < j->end && (*j->p == ' ' || *j->p == '\t' || *j->p == '\n' || *j->p == '\r'))
        j->p++;
}

/* the next non-blank character, or -1 at the end */
static int js_peek(js *j)
{
    js_ws(j);
    return j->p < j->end ? (unsigned char)*j->p : -1;
}

static int js_hex(int c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

/* A string at the cursor: decoded into buf (at most cap - 1 bytes, NUL-terminated; *len = its full decoded
 * length, which may exceed cap - 1: then buf holds the beginning) -- buf may be NULL to only validate. */
static ltc_status js_string(js *j, char *buf, size_t cap, size_t *len)
{
    size_t n = 0;
    if (js_peek(j) != '"')
        return js_fail(j, "expects a string");
    j->p++;
    for (;;) {
        unsigned char c;
        uint32_t cp;
        char enc[4];
        size_t k, m = 0;
        if (j->p >= j->end)
            return js_fail(j, "string does not end");
        c = (unsigned char)*j->p++;
        if (c == '"')
            break;
        if (c < 0x20)
            return js_fail(j, "string holds a control character");
        if (c != '\\') {
            enc[m++] = (char)c;
        } else {
            if (j->p >= j->end)
                return js_fail(j, "string does not end");
            c = (unsigned char)*j->p++;
            switch (c) {
            case '"': case '\\': case '/': enc[m++] = (char)c; break;
            case 'b': enc[m++] = '\b'; break;
            case 'f': enc[m++] = '\f'; break;
            case 'n': enc[m++] = '\n'; break;
            case 'r': enc[m++] = '\r'; break;
            case 't': enc[m++] = '\t'; break;
            case 'u':
                cp = 0;
                for (k = 0; k < 4; k++) {
                    int h = j->p < j->end ? js_hex((unsigned char)*j->p) : -1;
                    if (h < 0)
                        return js_fail(j, "has a bad \\u escape");
                    cp = cp << 4 | (uint32_t)h;
                    j->p++;
                }
                if (cp >= 0xd800 && cp < 0xdc00) { /* a surrogate pair */
                    uint32_t lo = 0;
                    if (j->end - j->p < 6 || j->p[0] != '\\' || j->p[1] != 'u')
                        return js_fail(j, "has an unpaired surrogate");
                    j->p += 2;
                    for (k = 0; k < 4; k++) {
                        int h = js_hex((unsigned char)*j->p);
                        if (h < 0)
                            return js_fail(j, "has a bad \\u escape");
                        lo = lo << 4 | (uint32_t)h;
                        j->p++;
                    }
                    if (lo < 0xdc00 || lo >= 0xe000)
                        return js_fail(j, "has an unpaired surrogate");
                    cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
                } else if (cp >= 0xdc00 && cp < 0xe000) {
                    return js_fail(j, "has an unpaired surrogate");
                }
                if (cp == 0)
                    return js_fail(j, "has a \\u0000 escape");
                if (cp < 0x80) {
                    enc[m++] = (char)cp;
                } else if (cp < 0x800) {
                    enc[m++] = (char)(0xc0 | cp >> 6);
                    enc[m++] = (char)(0x80 | (cp & 0x3f));
                } else if (cp < 0x10000) {
                    enc[m++] = (char)(0xe0 | cp >> 12);
                    enc[m++] = (char)(0x80 | ((cp >> 6) & 0x3f));
                    enc[m++] = (char)(0x80 | (cp & 0x3f));
                } else {
                    enc[m++] = (char)(0xf0 | cp >> 18);
                    enc[m++] = (char)(0x80 | ((cp >> 12) & 0x3f));
                    enc[m++] = (char)(0x80 | ((cp >> 6) & 0x3f));
                    enc[m++] = (char)(0x80 | (cp & 0x3f));
                }
                break;
            default:
                return js_fail(j, "has a bad escape");
            }
        }
        for (k = 0; k < m; k++, n++)
            if (buf && n + 1 < cap)
                buf[n] = enc[k];
    }
    if (buf && cap)
        buf[n < cap ? n : cap - 1] = 0;
    if (len)
        *len = n;
    return LTC_OK;
}

/* A number at the cursor (RFC 8259's grammar exactly), converted with strtod. */
static ltc_status js_number(js *j, double *out)
{
    const char *s;
    char tmp[64];
    size_t n;
    js_ws(j);
    s = j->p;
    if (j->p < j->end && *j->p == '-')
        j->p++;
    if (j->p >= j->end)
        return js_fail(j, "expects a number");
    if (*j->p == '0') {
        j->p++;
    } else if (*j->p >= '1' && *j->p <= '9') {
        while (j->p < j->end && *j->p >= '0' && *j->p <= '9')
            j->p++;
    } else {
        return js_fail(j, "expects a number");
    }
    if (j->p < j->end && *j->p == '.') {
        j->p++;
        if (j->p >= j->end || !(*j->p >= '0' && *j->p <= '9'))
            return js_fail(j, "has a number without digits after its point");
        while (j->p < j->end && *j->p >= '0' && *j->p <= '9')
            j->p++;
    }
    if (j->p < j->end && (*j->p == 'e' || *j->p == 'E')) {
        j->p++;
        if (j->p < j->end && (*j->p == '+' || *j->p == '-'))
            j->p++;
        if (j->p >= j->end || !(*j->p >= '0' && *j->p <= '9'))
            return js_fail(j, "has a number without exponent digits");
        while (j->p < j->end && *j->p >= '0' && *j->p <= '9')
            j->p++;
    }
    n = (size_t)(j->p - s);
    if (out) {
        if (n >= sizeof tmp) /* a double needs at most 17 significant digits; 63 characters is plenty */
            return js_fail(j, "has a number of more than 63 characters (that one is kept)");
        memcpy(tmp, s, n);
        tmp[n] = 0;
        *out = strtod(tmp, NULL);
    }
    return LTC_OK;
}

static ltc_status js_literal(js *j, const char *word)
{
    size_t n = strlen(word);
    if ((size_t)(j->end - j->p) < n || memcmp(j->p, word, n) != 0)
        return js_fail(j, "has an unknown literal");
    j->p += n;
    return LTC_OK;
}

static ltc_status js_skip_depth(js *j, int depth);

/* Members of an object: call after js_object_begin; *more = 1 with the key in key[] (truncated to
 * JS_KEY_MAX - 1; *key_len its full length) and the cursor at its value, 0 after the closing brace. */
static ltc_status js_object_next(js *j, int *first, char key[JS_KEY_MAX], size_t *key_len, int *more)
{
    int c = js_peek(j);
    ltc_status s;
    if (c == '}') {
        j->p++;
        *more = 0;
        return LTC_OK;
    }
    if (!*first) {
        if (c != ',')
            return js_fail(j, "expects ',' or '}' in an object");
        j->p++;
    }
    *first = 0;
    if ((s = js_string(j, key, JS_KEY_MAX, key_len)) != LTC_OK)
        return s;
    if (js_peek(j) != ':')
        return js_fail(j, "expects ':' after a key");
    j->p++;
    *more = 1;
    return LTC_OK;
}

static ltc_status js_object_begin(js *j, int *first)
{
    if (js_peek(j) != '{')
        return js_fail(j, "expects an object");
    j->p++;
    *first = 1;
    if (js_peek(j) == '}')
        return LTC_OK;
    return LTC_OK;
}

/* Elements of an array: *more = 1 with the cursor at the next element, 0 after the closing bracket. */
static ltc_status js_array_next(js *j, int *first, int *more)
{
    int c = js_peek(j);
    if (c == ']') {
        j->p++;
        *more = 0;
        return LTC_OK;
    }
    if (!*first) {
        if (c != ',')
            return js_fail(j, "expects ',' or ']' in an array");
        j->p++;
        if (js_peek(j) == ']')
            return js_fail(j, "has a ',' before ']'");
    }
    *first = 0;
    *more = 1;
    return LTC_OK;
}

static ltc_status js_array_begin(js *j, int *first)
{
    if (js_peek(j) != '[')
        return js_fail(j, "expects an array");
    j->p++;
    *first = 1;
    return LTC_OK;
}

static ltc_status js_skip_depth(js *j, int depth)
{
    int c = js_peek(j), first, more;
    char key[JS_KEY_MAX];
    size_t kl;
    ltc_status s;
    if (depth > JS_MAX_DEPTH)
        return js_fail(j, "nests deeper than 1000");
    switch (c) {
    case '{':
        if ((s = js_object_begin(j, &first)) != LTC_OK)
            return s;
        for (;;) {
            if ((s = js_object_next(j, &first, key, &kl, &more)) != LTC_OK)
                return s;
            if (!more)
                return LTC_OK;
            if ((s = js_skip_depth(j, depth + 1)) != LTC_OK)
                return s;
        }
    case '[':
        if ((s = js_array_begin(j, &first)) != LTC_OK)
            return s;
        for (;;) {
            if ((s = js_array_next(j, &first, &more)) != LTC_OK)
                return s;
            if (!more)
                return LTC_OK;
            if ((s = js_skip_depth(j, depth + 1)) != LTC_OK)
                return s;
        }
    case '"':
        return js_string(j, NULL, 0, NULL);
    case 't':
        return js_literal(j, "true");
    case 'f':
        return js_literal(j, "false");
    case 'n':
        return js_literal(j, "null");
    case -1:
        return js_fail(j, "ends where a value should be");
    default:
        return js_number(j, NULL);
    }
}

/* Skip (and validate) the value at the cursor. */
static ltc_status js_skip(js *j, int depth)
{
    return js_skip_depth(j, depth);
}

/* The kind of the value at the cursor: '{', '[', '"', 'n' (number), 't' / 'f' (booleans), 'z' (null), 0 (end). */
static int js_kind(js *j)
{
    int c = js_peek(j);
    if (c == '{' || c == '[' || c == '"')
        return c;
    if (c == 't' || c == 'f')
        return c;
    if (c == 'n')
        return 'z';
    if (c == '-' || (c >= '0' && c <= '9'))
        return 'n';
    return 0;
}

#endif
