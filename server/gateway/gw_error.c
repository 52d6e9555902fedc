/* gw_error.c — code names and the error filler. */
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

int gw_fail(gw_error *err, gw_code code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return -1;
}
