/* soak.h — fieldsim-soak: long-running load with faults against one server.
 *
 * The rig (soak_main.c) is one parent process that forks short-lived
 * children ("actors"), each playing one role for a bounded lifetime, and
 * kills some of them with SIGKILL on purpose. Children report to the parent
 * over one shared pipe in single lines (< PIPE_BUF, so lines from different
 * children never interleave):
 *
 *   "<pid> inst <id>"                     an instance this child created
 *   "<pid> lat <us> <us> ..."             command-to-state latencies
 *   "<pid> cnt <sent> <acked> <ids> <replies> <states> <expected_states>"
 *                                         running totals (latest wins)
 *   "<pid> lost <n> <why>"                commands never seen applied (a
 *                                         clean end of a reliable path)
 *   "<pid> err <kind> <detail>"           an error by kind
 *   "<pid> done"                          clean end
 *
 * Every loop in a child and in the parent is bounded in count and time.
 * Ownership: plain values. Threading: none (processes instead).
 */
#ifndef FS_SOAK_H
#define FS_SOAK_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

typedef enum {
    SOAK_WS_OPERATOR = 0, /* create, lease, subscribe, command at 50 Hz; check the echo */
    SOAK_DDS_CONTROLLER,  /* the same over DDS (reliable commands) */
    SOAK_OBSERVER,        /* subscribe to existing instances at a rate; count states */
    SOAK_STORM,           /* a burst of connect/hello/subscribe/close (and aborts) */
    SOAK_STALLED,         /* subscribe fast, then stop reading */
    SOAK_MALFORMED,       /* bad JSON, wrong types, unknown ops, oversized and bad frames */
    SOAK_LOCKSTEP,        /* a lock-step controller that steps, then vanishes */
    SOAK_N_ROLES
} soak_role;

const char *soak_role_name(soak_role r);

typedef struct soak_opts {
    double duration_s;                            /* whole run */
    double report_s;                              /* interval report period */
    double fault_s;                               /* one fault every fault_s */
    int ws_operators, dds_controllers, observers; /* population kept up */
    double life_min_s, life_max_s;                /* actor lifetimes */
    double cmd_hz;                                /* operator / controller command rate */
    double sub_hz;                                /* subscription rate asked */
    const char *host;
    int port, domain;
    pid_t server_pid;           /* for /proc sampling; 0 = unknown */
    const char *csv;            /* time series (one row per sample) */
    const char *latency_csv;    /* latency summary per report interval */
    double rss_growth_limit;    /* fail when RSS grew by more than this factor ... */
    double rss_growth_slack_mb; /* ... plus this many MB (between warm-up and end) */
    double rss_flat_mb;         /* fail when RSS after warm-up rose by more (quarter medians) */
    double trend_limit_mb_h;    /* fail on a heap trend above this (MB/h, with confidence) */
    const char *series;         /* heap series file continued across runs (NULL: none) */
    const char *log_dir;        /* --spawn: the server's log goes here (NULL: a temp dir) */
    int no_dds;
} soak_opts;

/* Run one actor to its end (or until killed). Writes report lines to fd.
 * Returns the exit status for _exit. */
int soak_actor_run(const soak_opts *o, soak_role role, int fd, unsigned seed, double life_s);

/* Report-line helpers for actors (format and write one line to fd). */
void soak_say(int fd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#endif
