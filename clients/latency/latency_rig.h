/* latency_rig.h — shared types of fieldsim-latency, the latency rig
 * (latency.c: the options, the runs and the WebSocket transport;
 * (latency_loop.c: the WebSocket event loop; latency_dds.c: the DDS
 * transport).
 * Threading: over WebSocket one loop thread drives every ctl (default) or
 * one controller thread per ctl (--thread-per-client, and always over DDS);
 * the DDS state callback (a Cyclone thread) writes only the atomics of a
 * ctl. Times in seconds.
 */
#ifndef FS_LATENCY_RIG_H
#define FS_LATENCY_RIG_H

#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "gwc.h"
#include "rig_stats.h"

#define MAX_RUNS        16
#define MAX_CLIENTS     1000
#define MAX_SERVER_ARGS 16

typedef struct opts {
    const char *host, *spawn, *machine, *csv, *samples_csv;
    const char *log_dir; /* --spawn: the server's log goes here (NULL: a new temp dir) */
    const char *hops;    /* --hops FILE: the server's per-hop trace (NULL: none) */
    int port;
    int clients[MAX_RUNS], n_runs;
    int commands;
    int dds, domain;
    int load;              /* extra instances created for the run (--load) */
    int thread_per_client; /* WebSocket: a thread per controller, not one event loop */
    int echo;              /* --echo: the floor, against a plain WebSocket echo server */
    const char *server_args[MAX_SERVER_ARGS]; /* --server-arg: for the spawned fieldsimd */
    int n_server_args;
    double hz, publish_hz, sub_rate, timeout;
} opts;

typedef struct run_shared {
    const opts *o;
    pthread_mutex_t lock;
    pthread_mutex_t setup_lock; /* one controller sets up at a time */
    pthread_barrier_t start;
    rig_samples lat; /* seconds */
    unsigned lost, setup_failed;
    char first_error[256];
} run_shared;

/* One command as the rig saw it (--hops): CLOCK_MONOTONIC s. */
typedef struct lat_hop_sample {
    uint64_t seq;
    double t_send, t_seen;
} lat_hop_sample;

typedef struct ctl {
    run_shared *sh;
    int index;
    fs_gwc *g;
    fs_wsc *echo_ws; /* --echo: the connection to the echo server (g is NULL) */
    char instance[64];
    _Atomic uint64_t seen_seq; /* highest "seq" seen in a state of our instance */
    /* DDS: `pending` is the command waited for; the callback stamps
     * t_seen_ns (CLOCK_MONOTONIC ns) each time seen_seq grows. */
    _Atomic uint64_t pending;
    _Atomic int64_t t_seen_ns;
    _Atomic uint64_t dds_instance; /* 0 until created */
    int dds_machine;
    unsigned rnd;         /* the send schedule's jitter (rand_r state) */
    sem_t seen;           /* DDS: posted by the callback when t_seen_ns is stamped */
    lat_hop_sample *hops; /* --hops: every command seen applied (the controller's thread) */
    size_t n_hops, cap_hops;
} ctl;

/* latency_hops.c (--hops): note a command; after the run, join the rig's
 * commands of one run with the server's trace file and print the per-hop
 * table. 0 or -1 (the file cannot be read). */
void lat_hops_note(ctl *c, uint64_t seq, double t_send, double t_seen);
int lat_hops_report(const char *path, int clients, ctl *cs, int n);

/* The send schedule of one controller (latency.c): its first send after
 * `start`, and the send after one at t_prev. */
double lat_first_send(ctl *c, double start);
double lat_next_send(ctl *c, double t_prev);

/* The WebSocket transport (latency.c): connect, create, take the lease and
 * subscribe (0, or -1 with the error noted in c->sh); send command seq. */
int lat_ws_setup(ctl *c);
int lat_ws_send(ctl *c, uint64_t seq);
/* The controller's connection, whichever server it talks to: its socket (-1
 * when set-up failed); read and dispatch what has arrived (seen_seq
 * advances; -1 when closed); close it (NULL after). */
int lat_ws_fd(const ctl *c);
int lat_ws_poll(ctl *c);
void lat_ws_close(ctl *c);
/* Every command of every set-up controller of cs[0..n-1] (those with a
 * connection) on the calling thread, into sh->lat and sh->lost.
 * 0, or -1 with err when the loop cannot be set up (latency_loop.c). */
int lat_ws_loop(run_shared *sh, ctl *cs, int n, char *err, size_t errlen);

/* The DDS transport: one participant shared by every controller. */
int lat_dds_init(const opts *o, char *err, size_t errlen);
void lat_dds_fini(void);
int lat_dds_setup(ctl *c, char *err, size_t errlen); /* create + take control */
int lat_dds_send(ctl *c, uint64_t seq);
/* Block until the callback stamped the pending command, or deadline
 * (fs_wsc_now() clock). 0 or -1 (timeout). */
int lat_dds_wait(ctl *c, double deadline);
void lat_dds_teardown(ctl *c); /* destroy the instance */
/* --load: create k background instances / destroy them. 0 or -1. */
int lat_dds_load(int k, char *err, size_t errlen);
void lat_dds_unload(void);

#endif
