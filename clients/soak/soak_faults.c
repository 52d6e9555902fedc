/* soak_faults.c — the misbehaving actors of fieldsim-soak: a reconnect
 * storm, a client that stops reading, and a client that sends malformed and
 * oversized messages and bad frames. (Clients killed with SIGKILL and the
 * vanishing lock-step controller are done by the parent, soak_main.c.) */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gwc.h"
#include "soak.h"

#define STORM_CONNECTIONS 40           /* per storm */
#define OVERSIZE_BYTES    (200u << 10) /* > the gateway's 64 KiB message limit */
#define ANSWER_WAIT       2.0          /* s for an error reply or a close */

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

static const char *first_anchor(const char *anchors, char *buf, size_t cap)
{
    snprintf(buf, cap, "%s", anchors);
    char *comma = strchr(buf, ',');
    if (comma)
        *comma = 0;
    return buf;
}

static int storm(const soak_opts *o, int fd, unsigned seed, const char *anchors)
{
    char err[256], a[64];
    const char *inst = first_anchor(anchors, a, sizeof a);
    unsigned failed = 0;
    double t0 = fs_wsc_now();
    for (unsigned i = 0; i < STORM_CONNECTIONS && fs_wsc_now() - t0 < 20; i++) {
        fs_gwc *g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
        if (!g) {
            failed++;
            continue;
        }
        if (inst[0])
            fs_gwc_subscribe(g, inst, 50, "[]", 2, err, sizeof err);
        /* A third vanish without a close frame, the rest close properly. */
        if ((i + seed) % 3 == 0)
            fs_gwc_abort(g);
        else
            fs_gwc_close(g);
    }
    if (failed)
        soak_say(fd, "err storm_connect %u of %u connections failed (%s)", failed,
                 STORM_CONNECTIONS, err);
    return failed ? 1 : 0;
}

static int stalled(const soak_opts *o, int fd, double life, const char *anchors)
{
    char err[256], list[256];
    fs_gwc *g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
    if (!g) {
        soak_say(fd, "err connect %s", err);
        return 1;
    }
    snprintf(list, sizeof list, "%s", anchors);
    for (char *save = NULL, *id = strtok_r(list, ",", &save); id; id = strtok_r(NULL, ",", &save))
        fs_gwc_subscribe(g, id, 1000, NULL, 5, err, sizeof err); /* every field, fast */
    /* Now never read again: the gateway must bound what this costs it. */
    nap(life);
    fs_gwc_abort(g);
    return 0;
}

/* One malformed case: what to send, and how. */
typedef enum { SEND_TEXT, SEND_BINARY, SEND_FRAME, SEND_RAW } send_kind;
typedef struct bad_case {
    const char *name;
    send_kind how;
    int opcode, fin;
    const char *text; /* NULL: generated (see make_payload) */
} bad_case;

static const bad_case CASES[] = {
    {"not_json", SEND_TEXT, 0, 0, "this is not json"},
    {"json_array", SEND_TEXT, 0, 0, "[1, 2, 3]"},
    {"op_not_string", SEND_TEXT, 0, 0, "{\"op\": 5}"},
    {"unknown_op", SEND_TEXT, 0, 0, "{\"op\": \"launch_missiles\", \"id\": 1}"},
    {"command_without_lease", SEND_TEXT, 0, 0,
     "{\"op\": \"command\", \"instance\": \"ANCHOR\", \"seq\": 1, \"fields\": {\"axis\": "
     "[1,1,1]}}"},
    {"command_bad_type", SEND_TEXT, 0, 0,
     "{\"op\": \"command\", \"instance\": \"ANCHOR\", \"seq\": \"x\"}"},
    {"subscribe_negative_rate", SEND_TEXT, 0, 0,
     "{\"op\": \"subscribe\", \"instance\": \"ANCHOR\", \"rate\": -5}"},
    {"unknown_instance", SEND_TEXT, 0, 0, "{\"op\": \"subscribe\", \"instance\": \"no-such\"}"},
    {"duplicate_keys", SEND_TEXT, 0, 0, "{\"op\": \"ping\", \"op\": \"destroy\"}"},
    {"deep_nesting", SEND_TEXT, 0, 0, NULL},
    {"oversized", SEND_TEXT, 0, 0, NULL},
    {"binary_frame", SEND_BINARY, 0, 0, "{\"op\": \"ping\"}"},
    {"orphan_continuation", SEND_FRAME, 0x0, 1, "{\"op\": \"ping\"}"},
    {"reserved_opcode", SEND_FRAME, 0x3, 1, "x"},
    {"long_ping", SEND_FRAME, 0x9, 1, NULL},
    {"raw_garbage", SEND_RAW, 0, 0, "\xff\xfe\xfd\xfc garbage \x00\x01"},
};

static char *make_payload(const bad_case *c, size_t *len)
{
    if (strcmp(c->name, "deep_nesting") == 0) {
        size_t depth = 20000;
        char *p = malloc(2 * depth + 1);
        memset(p, '[', depth);
        memset(p + depth, ']', depth);
        p[2 * depth] = 0;
        *len = 2 * depth;
        return p;
    }
    if (strcmp(c->name, "oversized") == 0) {
        char *p = malloc(OVERSIZE_BYTES + 64);
        int n = snprintf(p, 64, "{\"op\": \"ping\", \"pad\": \"");
        memset(p + n, 'x', OVERSIZE_BYTES);
        memcpy(p + n + OVERSIZE_BYTES, "\"}", 3);
        *len = (size_t)n + OVERSIZE_BYTES + 2;
        return p;
    }
    /* long_ping: a control frame over 125 bytes is a protocol error. */
    char *p = malloc(201);
    memset(p, 'p', 200);
    p[200] = 0;
    *len = 200;
    return p;
}

/* Send one case on g and wait for an error message or a close.
 * Returns 1 error reply, 2 closed, 0 nothing (bad), -1 accepted (bad). */
static int run_case(fs_gwc *g, const bad_case *c, const char *anchor)
{
    fs_wsc *ws = fs_gwc_ws(g);
    size_t len = 0;
    char *owned = NULL;
    char buf[512];
    const char *payload = c->text;
    if (!payload) {
        owned = make_payload(c, &len);
        payload = owned;
    } else {
        /* Substitute a real instance id for ANCHOR. */
        const char *at = strstr(payload, "ANCHOR");
        if (at) {
            snprintf(buf, sizeof buf, "%.*s%s%s", (int)(at - payload), payload, anchor, at + 6);
            payload = buf;
        }
        len = c->how == SEND_RAW ? 15 : strlen(payload); /* the garbage holds a NUL */
    }
    int rc = 0;
    switch (c->how) {
    case SEND_TEXT:
        rc = fs_wsc_send_text(ws, payload, len);
        break;
    case SEND_BINARY:
        rc = fs_wsc_send_frame(ws, 0x2, 1, payload, len);
        break;
    case SEND_FRAME:
        rc = fs_wsc_send_frame(ws, c->opcode, c->fin, payload, len);
        break;
    case SEND_RAW:
        rc = fs_wsc_send_raw(ws, payload, len);
        break;
    }
    free(owned);
    if (rc != 0)
        return 2; /* the server already closed on us */
    double deadline = fs_wsc_now() + ANSWER_WAIT;
    while (fs_wsc_now() < deadline) {
        const char *m;
        size_t ml;
        int r = fs_wsc_recv(ws, deadline - fs_wsc_now(), &m, &ml);
        if (r < 0)
            return 2;
        if (r == 0)
            break;
        json_t *j = json_loadb(m, ml, 0, NULL);
        const char *type = json_string_value(json_object_get(j, "type"));
        int verdict = type && strcmp(type, "error") == 0   ? 1
                      : type && strcmp(type, "reply") == 0 ? -1
                                                           : 0;
        json_decref(j);
        if (verdict)
            return verdict;
        /* a state or directory message: keep waiting */
    }
    return 0;
}

static int malformed(const soak_opts *o, int fd, const char *anchors)
{
    char err[256], a[64];
    const char *anchor = first_anchor(anchors, a, sizeof a);
    fs_gwc *g = NULL;
    unsigned bad = 0, errors = 0, closes = 0;
    for (size_t i = 0; i < sizeof CASES / sizeof CASES[0]; i++) {
        if (!g)
            g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
        if (!g) {
            soak_say(fd, "err connect %s", err);
            return 1;
        }
        int r = run_case(g, &CASES[i], anchor[0] ? anchor : "1");
        if (r == 1)
            errors++;
        else if (r == 2) {
            closes++;
            fs_gwc_abort(g);
            g = NULL;
        } else {
            bad++;
            soak_say(fd, "err malformed_%s %s", r < 0 ? "accepted" : "no_answer", CASES[i].name);
        }
    }
    fs_gwc_close(g);
    /* The server is still there and still answers. */
    g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
    if (!g) {
        soak_say(fd, "err malformed_server_gone %s", err);
        return 1;
    }
    json_t *r = fs_gwc_call(g, json_pack("{s:s}", "op", "ping"), 5, err, sizeof err);
    if (!r)
        soak_say(fd, "err malformed_no_ping %s", err);
    json_decref(r);
    fs_gwc_close(g);
    soak_say(fd, "cnt 0 0 %u %u 0 0", (unsigned)(sizeof CASES / sizeof CASES[0]), errors + closes);
    return bad ? 1 : 0;
}

int soak_faults_run(const soak_opts *o, soak_role role, int fd, unsigned seed, double life,
                    const char *anchors);

int soak_faults_run(const soak_opts *o, soak_role role, int fd, unsigned seed, double life,
                    const char *anchors)
{
    switch (role) {
    case SOAK_STORM:
        return storm(o, fd, seed, anchors);
    case SOAK_STALLED:
        return stalled(o, fd, life, anchors);
    case SOAK_MALFORMED:
        return malformed(o, fd, anchors);
    default:
        return 2;
    }
}
