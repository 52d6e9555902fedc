/* joy_transport.h — how fieldsim-joy reaches an instance: the WebSocket
 * gateway (joy_ws.c, the default) or DDS (joy_dds.c). The station
 * (joy_station.c) drives either through these four calls.
 *
 * Ownership: a transport owns its connection; joy_transport_destroy frees
 * it. Threading: the station's thread only. Times in seconds.
 */
#ifndef FS_JOY_TRANSPORT_H
#define FS_JOY_TRANSPORT_H

#include <stddef.h>
#include <stdint.h>

#include "joy_map.h"

typedef struct joy_seen {
    uint64_t seq;  /* highest "last command applied" seen in a state */
    uint64_t step; /* of that state */
    double sim_time;
    unsigned states; /* state messages received by this poll */
} joy_seen;

typedef struct joy_transport_ops {
    /* Connect if not connected; attach to `instance` (in/out: "" = create one
     * of `machine` with create_params when allowed, and write its id back);
     * take the control lease (force: admin takeover); subscribe to its
     * state at rate_hz. 0, or -1 with a reason in err (the transport is then
     * disconnected and attach may be called again later). */
    int (*attach)(void *impl, const char *machine, const char *create_params, int may_create,
                  int force, double rate_hz, char *instance, size_t cap, char *err, size_t errlen);
    /* Send one command (the mapping's output, seq increasing). 0 or -1 (lost). */
    int (*send)(void *impl, const joy_mapping *m, const joy_output *out, uint64_t seq);
    /* Read what arrived within timeout; 0, or -1 when the server is lost. */
    int (*poll)(void *impl, double timeout_s, joy_seen *seen);
    /* Release the lease (best effort) and disconnect. */
    void (*detach)(void *impl);
    void (*destroy)(void *impl);
    const char *name; /* "ws" / "dds" */
} joy_transport_ops;

typedef struct joy_transport {
    const joy_transport_ops *ops;
    void *impl;
} joy_transport;

/* ws: host, port, token (NULL ok). */
int joy_transport_ws(joy_transport *t, const char *host, int port, const char *token);
/* ws: check `m` (borrowed; it must outlive the transport) against the
 * command fields the server announces for the machine at each attach; a
 * mapping that does not fit fails the attach with the reason. */
void joy_transport_ws_check(joy_transport *t, const joy_mapping *m);
/* Tests: drop the WebSocket link without a close frame (a cable pulled),
 * keeping the session id, so the next attach resumes the session. */
void joy_transport_ws_drop(joy_transport *t);
/* dds: domain id. -1 when this build has no DDS client. */
int joy_transport_dds(joy_transport *t, int domain, char *err, size_t errlen);

static inline void joy_transport_destroy(joy_transport *t)
{
    if (t->ops)
        t->ops->destroy(t->impl);
    t->ops = NULL;
    t->impl = NULL;
}

#endif
