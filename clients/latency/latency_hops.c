/* latency_hops.c — fieldsim-latency --hops FILE: where each command's time
 * went, hop by hop (WebSocket only).
 *
 * The server writes one line per traced command to FILE (fieldsimd
 * --trace-hops FILE; the line format is documented in the gateway's
 * gw_trace.h): the CLOCK_MONOTONIC times at which the gateway received the
 * frame, dispatched it, posted it to the mailbox, the worker took it, the
 * first state with it was published, fanned out and written to the socket.
 * The rig keeps, per command, its own send and receive times on the same
 * clock (same host). Joined on (instance, seq), the intervals between
 * consecutive hops add up to the command-to-state latency the rig measured:
 *
 *   send->receive    rig write, loopback, the service thread reaching the frame
 *   receive->dispatch  parse
 *   dispatch->mailbox  decode, post
 *   mailbox->step    wait for the next step boundary (and a busy worker)
 *   step->publish    step, observe, listeners before the gateway's
 *   publish->fanout  waking the service thread, its other work first
 *   fanout->write    waiting for the writeable callback (other clients' writes first)
 *   write->seen      lws_write, loopback, the rig's thread waking and parsing
 *
 * For each hop: p50, p99, p99.9 and max; and over the slowest 1 % of the
 * commands (by total), the mean of each hop, which says where a tail comes
 * from. Figures only; no verdict.
 */
#include "latency_rig.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { N_SERVER_HOPS = 7, N_INTERVALS = N_SERVER_HOPS + 1 };

static const char *const interval_names[N_INTERVALS] = {
    "send->receive", "receive->dispatch", "dispatch->mailbox", "mailbox->step",
    "step->publish", "publish->fanout",   "fanout->write",     "write->seen"};

typedef struct trace_line {
    char instance[32];
    uint64_t seq;
    int64_t t[N_SERVER_HOPS];
} trace_line;

void lat_hops_note(ctl *c, uint64_t seq, double t_send, double t_seen)
{
    if (c->n_hops == c->cap_hops) {
        size_t cap = c->cap_hops ? 2 * c->cap_hops : 256;
        lat_hop_sample *a = realloc(c->hops, cap * sizeof *a);
        if (!a)
            return;
        c->hops = a;
        c->cap_hops = cap;
    }
    c->hops[c->n_hops++] = (lat_hop_sample){seq, t_send, t_seen};
}

static int by_key(const void *a, const void *b)
{
    const trace_line *x = a, *y = b;
    int d = strcmp(x->instance, y->instance);
    if (d)
        return d;
    return x->seq < y->seq ? -1 : x->seq > y->seq;
}

static trace_line *read_trace(const char *path, size_t *n_out)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    trace_line *v = NULL;
    size_t n = 0, cap = 0;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        trace_line t;
        if (sscanf(line,
                   "%31[^,],%" SCNu64 ",%" SCNd64 ",%" SCNd64 ",%" SCNd64 ",%" SCNd64 ",%" SCNd64
                   ",%" SCNd64 ",%" SCNd64,
                   t.instance, &t.seq, &t.t[0], &t.t[1], &t.t[2], &t.t[3], &t.t[4], &t.t[5],
                   &t.t[6]) != 9)
            continue; /* the header */
        if (n == cap) {
            cap = cap ? 2 * cap : 1024;
            trace_line *a = realloc(v, cap * sizeof *a);
            if (!a)
                break;
            v = a;
        }
        v[n++] = t;
    }
    fclose(f);
    qsort(v, n, sizeof *v, by_key);
    *n_out = n;
    return v;
}

typedef struct joined {
    double iv[N_INTERVALS]; /* s */
    double total;
} joined;

static int by_total_desc(const void *a, const void *b)
{
    const joined *x = a, *y = b;
    return x->total < y->total ? 1 : x->total > y->total ? -1 : 0;
}

int lat_hops_report(const char *path, int clients, ctl *cs, int n)
{
    size_t n_trace = 0;
    trace_line *tr = read_trace(path, &n_trace);
    if (!tr) {
        fprintf(stderr, "fieldsim-latency: cannot read the hop trace %s\n", path);
        return -1;
    }
    size_t cap = 0;
    for (int i = 0; i < n; i++)
        cap += cs[i].n_hops;
    joined *j = calloc(cap ? cap : 1, sizeof *j);
    size_t nj = 0, missing = 0;
    for (int i = 0; i < n && j; i++) {
        for (size_t k = 0; k < cs[i].n_hops; k++) {
            const lat_hop_sample *h = &cs[i].hops[k];
            trace_line key = {.seq = h->seq};
            snprintf(key.instance, sizeof key.instance, "%.*s", (int)sizeof key.instance - 1,
                     cs[i].instance);
            const trace_line *t = bsearch(&key, tr, n_trace, sizeof *tr, by_key);
            /* A backend that cannot tell step/publish times writes 0 for them. */
            if (!t || !t->t[3] || !t->t[4]) {
                missing++;
                continue;
            }
            joined *o = &j[nj++];
            o->iv[0] = 1e-9 * (double)t->t[0] - h->t_send;
            for (int s = 1; s < N_SERVER_HOPS; s++)
                o->iv[s] = 1e-9 * (double)(t->t[s] - t->t[s - 1]);
            o->iv[N_SERVER_HOPS] = h->t_seen - 1e-9 * (double)t->t[N_SERVER_HOPS - 1];
            o->total = h->t_seen - h->t_send;
        }
    }
    printf("per-hop breakdown, %d client(s): %zu commands traced, %zu not in the trace\n", clients,
           nj, missing);
    printf("%20s %9s %9s %9s %9s %14s\n", "hop", "p50_ms", "p99_ms", "p99.9_ms", "max_ms",
           "slowest1%_ms");
    qsort(j, nj, sizeof *j, by_total_desc);
    size_t n_slow = nj / 100 ? nj / 100 : (nj ? 1 : 0);
    rig_samples s = {0};
    for (int h = 0; h <= N_INTERVALS; h++) {
        rig_samples_clear(&s);
        double slow = 0;
        for (size_t k = 0; k < nj; k++) {
            double x = h < N_INTERVALS ? j[k].iv[h] : j[k].total;
            rig_samples_add(&s, x);
            if (k < n_slow)
                slow += x;
        }
        rig_summary sm;
        rig_summarize(&s, &sm);
        printf("%20s %9.3f %9.3f %9.3f %9.3f %14.3f\n",
               h < N_INTERVALS ? interval_names[h] : "total", sm.p50 * 1e3, sm.p99 * 1e3,
               sm.p999 * 1e3, sm.max * 1e3, n_slow ? slow / (double)n_slow * 1e3 : 0.0);
    }
    fflush(stdout);
    rig_samples_free(&s);
    free(j);
    free(tr);
    return 0;
}
