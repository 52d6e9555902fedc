/* gw_error.c — code names, the error filler, and the UTF-8 repair that keeps
 * every message encodable as JSON. */
#include "gw_error.h"

#include <stdarg.h>
#include <stdio.h>

const char *gw_code_name(gw_code code)
{
    switch (code) {
    case GW_OK:
        return "ok";
    case GW_E_BAD_JSON:
        return "bad_json";
    case GW_E_BAD_REQUEST:
        return "bad_request";
    case GW_E_UNKNOWN_OP:
        return "unknown_op";
    case GW_E_UNAUTHENTICATED:
        return "unauthenticated";
    case GW_E_FORBIDDEN:
        return "forbidden";
    case GW_E_NOT_FOUND:
        return "not_found";
    case GW_E_NO_LEASE:
        return "no_lease";
    case GW_E_LEASE_HELD:
        return "lease_held";
    case GW_E_BAD_FIELD:
        return "bad_field";
    case GW_E_RATE_LIMITED:
        return "rate_limited";
    case GW_E_LIMIT:
        return "limit";
    case GW_E_UNSUPPORTED:
        return "unsupported";
    case GW_E_BACKEND:
        return "backend";
    case GW_E_INTERNAL:
        return "internal";
    }
    return "internal";
}

/* Length of the well-formed UTF-8 sequence at s (RFC 3629: no overlongs,
 * no surrogates, nothing above U+10FFFF), or 0 if there is none. */
static size_t utf8_seq(const unsigned char *s)
{
    unsigned char c = s[0];
    if (c < 0x80)
        return 1;
    size_t n;
    unsigned char lo = 0x80, hi = 0xbf; /* allowed range of the second byte */
    if (c >= 0xc2 && c <= 0xdf)
        n = 2;
    else if (c >= 0xe0 && c <= 0xef) {
        n = 3;
        if (c == 0xe0)
            lo = 0xa0;
        if (c == 0xed)
            hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
        n = 4;
        if (c == 0xf0)
            lo = 0x90;
        if (c == 0xf4)
            hi = 0x8f;
    } else
        return 0;
    if (s[1] < lo || s[1] > hi)
        return 0;
    for (size_t i = 2; i < n; i++)
        if (s[i] < 0x80 || s[i] > 0xbf)
            return 0;
    return n;
}

size_t gw_utf8_repair(char *text)
{
    unsigned char *s = (unsigned char *)text;
    size_t fixed = 0;
    while (*s) {
        size_t n = utf8_seq(s);
        if (n == 0) {
            *s++ = '?';
            fixed++;
        } else {
            s += n;
        }
    }
    return fixed;
}

int gw_fail(gw_error *err, gw_code code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
        /* "%.40s" of a peer's text, or the buffer's end, may cut a character
         * in two; jansson then refuses the whole error and nothing is sent. */
        gw_utf8_repair(err->message);
    }
    return -1;
}
