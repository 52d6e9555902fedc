/* joy_station.h — the operator station loop of fieldsim-joy, independent of
 * main() so the integration test runs it in-process against a virtual pad.
 *
 * Each tick (1 / rate_hz of the mapping):
 *   1. read the pad (hot-plug handled by joy_pad);
 *   2. map it (joy_map_step) — or neutral when the pad is gone, the server
 *      is lost, or the station is not armed;
 *   3. when not attached, (re)attach with back-off: connect, find or create
 *      the instance, take the lease, subscribe;
 *   4. send the command, read the states, measure latency from the echoed
 *      "last command applied" sequence number.
 * Arming: after start, a reconnect or a re-plug the station sends neutral
 * until every mapped axis reads neutral (sticks centred) AND the operator
 * presses the mapping's arm button (start by default, as the browser
 * station's), so neither a stick held over while the link was down nor the
 * station by itself can move the machine when it returns.
 *
 * Ownership: the station borrows the pad and transport (caller frees them).
 * Threading: one thread (SDL's). Times in seconds (CLOCK_MONOTONIC).
 */
#ifndef FS_JOY_STATION_H
#define FS_JOY_STATION_H

#include <stdint.h>

#include "joy_mapfile.h"
#include "joy_pad.h"
#include "joy_transport.h"

#define JOY_SEQ_RING 1024 /* send times kept for the latency measurement */

typedef struct joy_status {
    int pad;      /* a controller is connected */
    int attached; /* connected, lease held */
    int armed;
    int stopped; /* joy_station_stop was called */
    char instance[64];
    uint64_t sent, seq, applied_seq, step;
    double sim_time;
    double latency_s, latency_avg_s; /* last, exponential average (NAN until the first) */
    unsigned attaches, failures, states;
    char error[160]; /* last attach/transport error, "" if none */
} joy_status;

typedef struct joy_station {
    joy_config cfg;
    joy_pad *pad;
    joy_transport *tr;
    int may_create, force;
    double sub_rate_hz;

    joy_map_state ms;
    joy_output out;
    double next_attach, backoff;
    double sent_at[JOY_SEQ_RING];
    int had_pad;
    joy_status st;
} joy_station;

/* instance: attach to this id ("" or NULL = create one when may_create). */
void joy_station_init(joy_station *s, const joy_config *cfg, joy_pad *pad, joy_transport *tr,
                      const char *instance, int may_create, int force);

/* One tick at time `now`; waits up to wait_s for states (use the time
 * left until the next tick). */
void joy_station_tick(joy_station *s, double now, double wait_s);

/* Release the lease and disconnect (sends neutral first when attached). */
void joy_station_stop(joy_station *s);

/* The one-line status, e.g.
 * "forwarder 3 | lease | armed | pad: Xbox | step 12034 t 12.03 s | lat 1.2 ms (avg 1.4) |
 *  swing +0.42 boom -0.10 stick +0.00". */
void joy_status_line(const joy_station *s, char *buf, size_t cap);

#endif
