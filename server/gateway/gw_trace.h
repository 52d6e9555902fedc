/* gw_trace.h — per-hop timestamps of operators' commands, a tracing option
 * (gateway key "trace_hops": a file path; fieldsimd --trace-hops FILE). Off
 * by default; when off, each hop costs one branch on a NULL pointer.
 *
 * For each instance the newest command an operator sent is followed through
 * the gateway and the engine and, once the first state that applied it has
 * been written to the operator's socket, one CSV line is appended:
 *
 *   instance,seq,receive_ns,dispatch_ns,mailbox_ns,step_ns,publish_ns,fanout_ns,write_ns
 *
 * all CLOCK_MONOTONIC ns (the same clock a rig on this host reads):
 *   receive   the service thread got the frame from libwebsockets
 *   dispatch  parsed, entering the command op
 *   mailbox   decoded, about to be posted into the instance's mailbox
 *   step      the worker took it from the mailbox (the step applying it begins)
 *   publish   the worker published the first state with it (the gateway's sink)
 *   fanout    the service thread's fan-out pass queued that state to the operator
 *   write     the writeable callback is about to lws_write() it (stamped
 *             before the call: on loopback the peer may have the frame
 *             before the call returns)
 * A command overtaken by a newer one before its state went out is not
 * written (the newer one is followed). step and publish are 0 from a backend
 * that does not report them (instances on another server, over DDS).
 *
 * Threading: everything here runs on the service thread, except that the
 * backend's sink stores step/publish times in gw_pub under its lock. The
 * file is flushed by the sweep (about once a second) and when the gateway
 * stops. */
#ifndef FS_GW_TRACE_H
#define FS_GW_TRACE_H

#include <stdint.h>
#include <stdio.h>

typedef enum gw_hop {
    GW_HOP_RECEIVE,
    GW_HOP_DISPATCH,
    GW_HOP_MAILBOX,
    GW_HOP_STEP,
    GW_HOP_PUBLISH,
    GW_HOP_FANOUT,
    GW_HOP_WRITE,
    GW_HOP_N
} gw_hop;

/* One followed command (seq 0: none). */
typedef struct gw_trace_cmd {
    uint64_t seq;
    int64_t t[GW_HOP_N];
} gw_trace_cmd;

int64_t gw_trace_now_ns(void);

/* Open the trace file (truncates it); NULL with errno on failure. */
FILE *gw_trace_open(const char *path);
/* One finished command's line. */
void gw_trace_write(FILE *f, const char *instance, const gw_trace_cmd *tc);

#endif
