/* gw_error.h — the error codes of the protocol (docs/protocol.md, "Errors").
 * An error is a stable machine-readable code plus one readable sentence. */
#ifndef FS_GW_ERROR_H
#define FS_GW_ERROR_H

#include <stddef.h>

typedef enum {
    GW_OK = 0,
    GW_E_BAD_JSON,        /* not JSON, or not a JSON object */
    GW_E_BAD_REQUEST,     /* a field missing or of the wrong type / range */
    GW_E_UNKNOWN_OP,      /* "op" names no operation */
    GW_E_UNAUTHENTICATED, /* no hello yet, or a bad token */
    GW_E_FORBIDDEN,       /* the role does not allow the operation */
    GW_E_NOT_FOUND,       /* no such instance / model / subscription */
    GW_E_NO_LEASE,        /* a command without holding the control lease */
    GW_E_LEASE_HELD,      /* another client holds the lease */
    GW_E_BAD_FIELD,       /* a command or subscription names an unknown field */
    GW_E_RATE_LIMITED,    /* too many messages per second */
    GW_E_LIMIT,           /* too many subscriptions, clients, ... */
    GW_E_UNSUPPORTED,     /* e.g. binary frames */
    GW_E_BACKEND,         /* the simulation refused (message says why) */
    GW_E_INTERNAL,
} gw_code;

typedef struct gw_error {
    gw_code code;
    char message[160];
} gw_error;

/* The wire name of a code ("bad_json", ...). */
const char *gw_code_name(gw_code code);

/* Replace in place every byte of text (NUL-terminated) that does not start
 * or belong to a well-formed UTF-8 sequence with '?', so a message cut at
 * any byte still encodes as JSON. Returns how many bytes it replaced. */
size_t gw_utf8_repair(char *text);

/* Fill err (may be NULL) and return -1, so callers can `return gw_fail(...)`.
 * The message is always well-formed UTF-8 (gw_utf8_repair). */
int gw_fail(gw_error *err, gw_code code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
