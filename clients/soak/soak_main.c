/* soak_main.c — fieldsim-soak: the parent of the soak rig (see soak.h).
 *
 *   fieldsim-soak [--duration S] [--report S] [--fault S]
 *                 [--spawn FIELDSIMD | --port P --domain N [--pid PID]]
 *                 [--ws N] [--dds N] [--observers N] [--life MIN,MAX]
 *                 [--cmd-hz F] [--sub-hz F] [--csv FILE] [--no-dds]
 *                 [--rss-growth F] [--rss-slack-mb M] [--rss-flat-mb M]
 *                 [--trend-limit MB_PER_H]
 *                 [--series FILE] [--log-dir DIR]
 *
 * Keeps a population of WebSocket operators, DDS controllers and observers
 * alive (each with a bounded lifetime, replaced when it ends), and every
 * --fault seconds injects one fault in turn: SIGKILL of a random actor, a
 * reconnect storm, a client that stops reading, malformed/oversized
 * messages, a lock-step controller that vanishes. Samples the server's RSS
 * and CPU every second (/proc) and the bytes its allocator has handed out
 * (fieldsim_heap_allocated_bytes on its /metrics), reports every --report
 * seconds and at the end. Stops by itself after --duration (+ the actors'
 * bounded wind-down). The heap series after warm-up is judged for a trend
 * (rig_trend.h); --series keeps it in a file that a later run against the
 * same server process continues (soak_series.h), for soaks run in chunks.
 * A server started with --spawn logs to --log-dir (default: a new
 * temporary directory), and the path is printed.
 *
 * Exit status: 0 all good; 1 something was lost (a reliable command never
 * shown applied, a reply missing), the server died, memory grew beyond
 * --rss-growth x + --rss-slack-mb between warm-up and the end, its RSS
 * after warm-up was not flat within --rss-flat-mb (default 1 MB: the last
 * quarter's median over the first quarter's), the heap
 * grew faster than --trend-limit MB/h (default 0.5) with confidence (the
 * slope less three standard errors above it), a malformed
 * message was accepted or unanswered, or a lock-step instance stayed stuck;
 * 2 usage or set-up error.
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fs_cli.h"
#include "gwc.h"
#include "rig_proc.h"
#include "rig_server.h"
#include "rig_metrics.h"
#include "rig_stats.h"
#include "rig_trend.h"
#include "soak.h"
#include "soak_series.h"

#define MAX_INST_PER_ACTOR 4
#define MAX_KINDS          64
#define LOCKSTEP_KILL_S    2.0  /* a lock-step controller lives this long, then SIGKILL */
#define LOCKSTEP_CHECK_S   2.5  /* after its death: 0.5 s timeout + margin */
#define WIND_DOWN_S        8.0  /* after the last lifetime: final waits + slack */
#define MAX_PENDING        256  /* destroys that got no answer, retried later */
#define MAX_UNKNOWN        64   /* instances no actor reported, watched for orphans */
#define ORPHAN_AFTER_S     30.0 /* an actor reports its instance within ms of the create */

typedef struct actor {
    pid_t pid;
    soak_role role;
    double start, life;
    int killed, reaped, clean; /* clean: said "done" */
    int n_inst;
    char inst[MAX_INST_PER_ACTOR][32];
    unsigned long long sent, acked;
    unsigned long ids, replies, states;
    double expected;
    double check_at; /* lock-step: when to check its instance; 0 = not pending */
    double kill_at;  /* lock-step: when to SIGKILL it; 0 = never */
} actor;

typedef struct kind_count {
    char kind[40];
    unsigned long n;
    char example[120];
} kind_count;

typedef struct rig {
    soak_opts o;
    rig_server srv;
    fs_gwc *admin;
    char anchors[2][32];
    int pipe_rd, pipe_wr;
    char linebuf[65536];
    size_t line_len;
    actor *a;
    size_t n_a, cap_a;
    unsigned seed;
    kind_count kinds[MAX_KINDS];
    unsigned n_kinds;
    char pending[MAX_PENDING][32]; /* instances whose destroy got no answer yet */
    unsigned n_pending;
    unsigned long destroys_retried;
    json_t *before; /* ids of the instances listed before the run */
    struct {
        char id[32];
        double since;
    } unknown[MAX_UNKNOWN]; /* listed, but no actor's, no anchor, not from before */
    unsigned n_unknown;
    unsigned long orphans_swept;
    unsigned long lost;
    char lost_example[200];
    rig_samples lat_ws, lat_dds, int_ws, int_dds, rep_ws, rep_dds, ratio_ws, ratio_obs;
    soak_series heap; /* allocator-owned MB and RSS after warm-up, maybe continued */
    double heap_now;  /* MB, the latest reading (NAN: none) */
    rig_proc_sample prev_proc;
    int have_proc;
    double cpu_sum, cpu_n;
    unsigned long faults[SOAK_N_ROLES + 1];
    unsigned long spawned[SOAK_N_ROLES];
    unsigned long killed;
    int server_died;
    unsigned instances_now;
    unsigned long long late_now, steps_now;
    unsigned long long late_kept, steps_kept; /* the last sample with instances */
    FILE *csv;
    double t_start;
} rig;

static volatile sig_atomic_t g_stop;
/* Self-test of the verdict (tests/rigs): SIGKILL our own server this many
 * seconds into the run; the rig must then exit non-zero. 0 = never. */
static double g_selftest_kill_s;
static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static double now_s(void)
{
    return fs_wsc_now();
}

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR && !g_stop)
        ;
}

static void count_kind(rig *r, const char *kind, const char *example)
{
    for (unsigned i = 0; i < r->n_kinds; i++)
        if (strcmp(r->kinds[i].kind, kind) == 0) {
            r->kinds[i].n++;
            return;
        }
    if (r->n_kinds == MAX_KINDS)
        return;
    kind_count *k = &r->kinds[r->n_kinds++];
    snprintf(k->kind, sizeof k->kind, "%s", kind);
    snprintf(k->example, sizeof k->example, "%s", example ? example : "");
    k->n = 1;
}

static unsigned long kind_n(const rig *r, const char *prefix)
{
    unsigned long n = 0;
    for (unsigned i = 0; i < r->n_kinds; i++)
        if (strncmp(r->kinds[i].kind, prefix, strlen(prefix)) == 0)
            n += r->kinds[i].n;
    return n;
}

static actor *actor_by_pid(rig *r, pid_t pid)
{
    for (size_t i = r->n_a; i-- > 0;)
        if (r->a[i].pid == pid)
            return &r->a[i];
    return NULL;
}

/* ---- children --------------------------------------------------------- */

static actor *spawn(rig *r, soak_role role, double life)
{
    if (r->n_a == r->cap_a) {
        size_t cap = r->cap_a ? 2 * r->cap_a : 256;
        actor *a = realloc(r->a, cap * sizeof *a);
        if (!a)
            return NULL;
        r->a = a;
        r->cap_a = cap;
    }
    unsigned seed = r->seed = r->seed * 1103515245u + 12345u;
    fflush(stdout);
    fflush(stderr);
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0) {
        count_kind(r, "fork", strerror(errno));
        return NULL;
    }
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL); /* no actor outlives the rig */
        if (getppid() != parent)
            _exit(3);
        close(r->pipe_rd);
        signal(SIGPIPE, SIG_IGN);
        signal(SIGINT, SIG_IGN); /* the parent decides when the run ends */
        _exit(soak_actor_run(&r->o, role, r->pipe_wr, seed >> 8, life));
    }
    actor *a = &r->a[r->n_a++];
    memset(a, 0, sizeof *a);
    a->pid = pid;
    a->role = role;
    a->start = now_s();
    a->life = life;
    r->spawned[role]++;
    return a;
}

static double rand_life(rig *r)
{
    r->seed = r->seed * 1103515245u + 12345u;
    double u = (double)((r->seed >> 8) & 0xffff) / 65535.0;
    return r->o.life_min_s + u * (r->o.life_max_s - r->o.life_min_s);
}

static unsigned alive(const rig *r, soak_role role)
{
    unsigned n = 0;
    for (size_t i = 0; i < r->n_a; i++)
        n += r->a[i].role == role && !r->a[i].reaped;
    return n;
}

/* ---- lines from the children ----------------------------------------- */

static void handle_line(rig *r, char *line)
{
    char *save = NULL;
    char *spid = strtok_r(line, " ", &save), *what = strtok_r(NULL, " ", &save);
    if (!spid || !what)
        return;
    actor *a = actor_by_pid(r, (pid_t)atoi(spid));
    if (!a)
        return;
    char *rest = save ? save : (char *)"";
    if (strcmp(what, "inst") == 0) {
        if (a->n_inst < MAX_INST_PER_ACTOR)
            snprintf(a->inst[a->n_inst++], sizeof a->inst[0], "%.31s", rest);
    } else if (strcmp(what, "lat") == 0) {
        rig_samples *all = a->role == SOAK_DDS_CONTROLLER ? &r->lat_dds : &r->lat_ws;
        rig_samples *iv = a->role == SOAK_DDS_CONTROLLER ? &r->int_dds : &r->int_ws;
        rig_samples *rp = a->role == SOAK_DDS_CONTROLLER ? &r->rep_dds : &r->rep_ws;
        for (char *t = strtok_r(NULL, " ", &save); t; t = strtok_r(NULL, " ", &save)) {
            double s = atof(t) * 1e-6;
            rig_samples_add(all, s);
            rig_samples_add(iv, s);
            rig_samples_add(rp, s);
        }
    } else if (strcmp(what, "cnt") == 0) {
        sscanf(rest, "%llu %llu %lu %lu %lu %lf", &a->sent, &a->acked, &a->ids, &a->replies,
               &a->states, &a->expected);
    } else if (strcmp(what, "lost") == 0) {
        unsigned long n = strtoul(rest, NULL, 10);
        r->lost += n ? n : 1;
        if (!r->lost_example[0])
            snprintf(r->lost_example, sizeof r->lost_example, "%s: %.150s", soak_role_name(a->role),
                     rest);
    } else if (strcmp(what, "err") == 0) {
        char *kind = strtok_r(NULL, " ", &save);
        count_kind(r, kind ? kind : "?", save);
    } else if (strcmp(what, "done") == 0) {
        a->clean = 1;
    }
}

static void read_lines(rig *r)
{
    for (;;) {
        ssize_t n = read(r->pipe_rd, r->linebuf + r->line_len, sizeof r->linebuf - r->line_len - 1);
        if (n <= 0)
            return;
        r->line_len += (size_t)n;
        r->linebuf[r->line_len] = 0;
        char *start = r->linebuf, *nl;
        while ((nl = strchr(start, '\n'))) {
            *nl = 0;
            handle_line(r, start);
            start = nl + 1;
        }
        r->line_len = strlen(start);
        memmove(r->linebuf, start, r->line_len);
        if (r->line_len > sizeof r->linebuf / 2)
            r->line_len = 0; /* a line this long is garbage */
    }
}

/* ---- the server through the admin connection -------------------------- */

/* One admin request: 0 with a reply (in *out when out is given), -1
 * without; *answered (when given) says whether the server answered at all
 * (a reply or an error), as opposed to no answer in time or no connection. */
static int admin_call(rig *r, json_t *req, json_t **out, int *answered)
{
    char err[256];
    if (answered)
        *answered = 0;
    if (!r->admin)
        r->admin = fs_gwc_open(r->o.host, r->o.port, NULL, NULL, 5, err, sizeof err);
    if (!r->admin) {
        json_decref(req); /* requests are stolen, as by fs_gwc_call */
        return -1;
    }
    json_t *rep = fs_gwc_call(r->admin, req, 5, err, sizeof err);
    if (!rep) {
        if (strstr(err, "connection closed") || strstr(err, "send failed")) {
            fs_gwc_abort(r->admin);
            r->admin = NULL;
        } else if (answered && !strstr(err, "no reply within"))
            *answered = 1;
        return -1;
    }
    if (answered)
        *answered = 1;
    if (out)
        *out = rep;
    else
        json_decref(rep);
    return 0;
}

static int admin_call_ok(rig *r, json_t *req, json_t **out)
{
    return admin_call(r, req, out, NULL);
}

static json_t *find_instance(json_t *list, const char *id)
{
    size_t i;
    json_t *v;
    json_array_foreach(json_object_get(list, "instances"), i, v)
    {
        const char *x = json_string_value(json_object_get(v, "id"));
        if (x && strcmp(x, id) == 0)
            return v;
    }
    return NULL;
}

static unsigned count_instances(rig *r)
{
    json_t *list = NULL;
    if (admin_call_ok(r, json_pack("{s:s}", "op", "list_instances"), &list) != 0)
        return 0;
    unsigned n = (unsigned)json_array_size(json_object_get(list, "instances"));
    json_decref(list);
    return n;
}

/* Destroy one instance; one whose destroy got no answer (a loaded server,
 * a dropped admin connection) is kept and asked again later, so a slow
 * moment does not leave instances behind that then look like a leak in the
 * server's memory. 0 when answered (an error answer too: "not found" is an
 * instance its actor destroyed itself). */
static int destroy_one(rig *r, const char *id)
{
    int answered;
    admin_call(r, json_pack("{s:s, s:s}", "op", "destroy", "instance", id), NULL, &answered);
    return answered ? 0 : -1;
}

static void destroy_instances(rig *r, actor *a)
{
    for (int i = 0; i < a->n_inst; i++)
        if (destroy_one(r, a->inst[i]) != 0 && r->n_pending < MAX_PENDING)
            snprintf(r->pending[r->n_pending++], sizeof r->pending[0], "%s", a->inst[i]);
    a->n_inst = 0; /* a "not found" is fine: it destroyed its own */
}

/* Whether the rig knows instance id: an anchor, one listed before the run,
 * one an actor reported and the rig has not destroyed yet, or a pending
 * destroy. */
static int known_instance(const rig *r, const char *id)
{
    if (strcmp(id, r->anchors[0]) == 0 || strcmp(id, r->anchors[1]) == 0)
        return 1;
    size_t i;
    json_t *v;
    json_array_foreach(r->before, i, v)
    {
        if (strcmp(json_string_value(v), id) == 0)
            return 1;
    }
    for (size_t k = 0; k < r->n_a; k++)
        for (int j = 0; j < r->a[k].n_inst; j++)
            if (strcmp(r->a[k].inst[j], id) == 0)
                return 1;
    for (unsigned k = 0; k < r->n_pending; k++)
        if (strcmp(r->pending[k], id) == 0)
            return 1;
    return 0;
}

/* An actor SIGKILLed between the server's create reply and its "inst" line
 * leaves an instance nobody will destroy: a rig artefact, not the server's,
 * which would grow the server's memory one instance at a time and pass for
 * a leak. Once listed for ORPHAN_AFTER_S without an owner it is destroyed
 * and counted (the summary says how many). */
static void sweep_orphans(rig *r, json_t *list, double now)
{
    size_t i;
    json_t *v;
    unsigned n = 0;
    struct {
        char id[32];
        double since;
    } next[MAX_UNKNOWN];
    json_array_foreach(json_object_get(list, "instances"), i, v)
    {
        const char *id = json_string_value(json_object_get(v, "id"));
        if (!id || known_instance(r, id))
            continue;
        double since = now;
        for (unsigned k = 0; k < r->n_unknown; k++)
            if (strcmp(r->unknown[k].id, id) == 0)
                since = r->unknown[k].since;
        if (now - since >= ORPHAN_AFTER_S) {
            r->orphans_swept++;
            if (destroy_one(r, id) != 0 && r->n_pending < MAX_PENDING)
                snprintf(r->pending[r->n_pending++], sizeof r->pending[0], "%s", id);
        } else if (n < MAX_UNKNOWN) {
            snprintf(next[n].id, sizeof next[n].id, "%s", id);
            next[n++].since = since;
        }
    }
    memcpy(r->unknown, next, n * sizeof next[0]);
    r->n_unknown = n;
}

/* Ask again for the destroys that got no answer; bounded by MAX_PENDING. */
static void retry_destroys(rig *r)
{
    unsigned kept = 0;
    for (unsigned i = 0; i < r->n_pending; i++) {
        r->destroys_retried++;
        if (destroy_one(r, r->pending[i]) != 0)
            memmove(r->pending[kept++], r->pending[i], sizeof r->pending[0]);
    }
    r->n_pending = kept;
}

/* A vanished lock-step controller must not freeze its instance. */
static void check_lockstep(rig *r, actor *a)
{
    json_t *list = NULL;
    a->check_at = 0;
    if (a->n_inst == 0)
        return;
    if (admin_call_ok(r, json_pack("{s:s}", "op", "list_instances"), &list) != 0) {
        count_kind(r, "admin_list", "list_instances failed");
        return;
    }
    json_t *e = find_instance(list, a->inst[0]);
    if (!e)
        count_kind(r, "lockstep_gone", a->inst[0]);
    else {
        const char *status = json_string_value(json_object_get(e, "status"));
        if (json_is_true(json_object_get(e, "lockstep")) &&
            !(status && strcmp(status, "running") == 0))
            count_kind(r, "lockstep_stuck", a->inst[0]);
    }
    json_decref(list);
    destroy_instances(r, a);
}

static void reap(rig *r)
{
    int st;
    pid_t pid;
    while ((pid = waitpid(-1, &st, WNOHANG)) > 0) {
        if (r->srv.pid > 0 && pid == r->srv.pid) {
            r->server_died = 1;
            r->srv.pid = -1;
            continue;
        }
        actor *a = actor_by_pid(r, pid);
        if (!a)
            continue;
        read_lines(r); /* its last words */
        a->reaped = 1;
        if (!a->killed && !a->clean)
            count_kind(r, "actor_crashed", soak_role_name(a->role));
        if (a->role == SOAK_WS_OPERATOR && a->expected > 0 && !a->killed)
            rig_samples_add(&r->ratio_ws, (double)a->states / a->expected);
        if (a->role == SOAK_OBSERVER && a->expected > 0 && !a->killed)
            rig_samples_add(&r->ratio_obs, (double)a->states / a->expected);
        if (a->role == SOAK_LOCKSTEP)
            a->check_at = now_s() + LOCKSTEP_CHECK_S;
        else
            destroy_instances(r, a);
    }
}

/* ---- faults ------------------------------------------------------------ */

static void kill_random(rig *r)
{
    size_t cand[4096], n = 0;
    for (size_t i = 0; i < r->n_a && n < 4096; i++) {
        actor *a = &r->a[i];
        if (!a->reaped && !a->killed &&
            (a->role == SOAK_WS_OPERATOR || a->role == SOAK_DDS_CONTROLLER ||
             a->role == SOAK_OBSERVER))
            cand[n++] = i;
    }
    if (n == 0)
        return;
    r->seed = r->seed * 1103515245u + 12345u;
    actor *a = &r->a[cand[(r->seed >> 8) % n]];
    a->killed = 1;
    kill(a->pid, SIGKILL);
    r->killed++;
}

static void fault(rig *r, unsigned k)
{
    static const soak_role order[] = {SOAK_N_ROLES /* = SIGKILL */, SOAK_STORM, SOAK_MALFORMED,
                                      SOAK_STALLED, SOAK_LOCKSTEP};
    soak_role f = order[k % (sizeof order / sizeof order[0])];
    r->faults[f]++;
    if (f == SOAK_N_ROLES) {
        kill_random(r);
    } else if (f == SOAK_LOCKSTEP) {
        actor *a = spawn(r, SOAK_LOCKSTEP, 30);
        if (a)
            a->kill_at = now_s() + LOCKSTEP_KILL_S;
    } else {
        spawn(r, f, f == SOAK_STALLED ? rand_life(r) : 30);
    }
}

/* ---- sampling and reports --------------------------------------------- */

static int server_alive(rig *r)
{
    if (r->srv.pid > 0)
        return rig_server_alive(&r->srv, NULL);
    if (r->o.server_pid > 0)
        return kill(r->o.server_pid, 0) == 0;
    return 1;
}

static void sample(rig *r)
{
    if (r->n_pending)
        retry_destroys(r);
    double t = now_s() - r->t_start;
    rig_proc_sample ps;
    int have = r->o.server_pid > 0 && rig_proc_read(r->o.server_pid, &ps) == 0;
    double cpu = NAN;
    if (have && r->have_proc) {
        cpu = 100.0 * rig_proc_cpu_share(&r->prev_proc, &ps);
        r->cpu_sum += cpu;
        r->cpu_n++;
    }
    double heap = NAN, hb;
    if (rig_metric_get(r->o.host, r->o.port, "fieldsim_heap_allocated_bytes", 1.0, &hb) == 0)
        heap = hb / 1048576.0;
    r->heap_now = heap;
    if (have) {
        r->prev_proc = ps;
        r->have_proc = 1;
        /* Skip warm-up (10 % of the run, at least 10 s and at most 120 s:
         * the heap settles over the first minute or two of churn, as the
         * allocator's and Cyclone's pools fill) before judging memory; a
         * run that continues a series is past it already. */
        double warm = fmin(120.0, fmax(10.0, 0.1 * r->o.duration_s));
        if (t >= warm || r->heap.continued) {
            soak_series_add(&r->heap, t, heap, (double)ps.rss / 1048576.0);
        }
    }
    json_t *list = NULL;
    if (admin_call_ok(r, json_pack("{s:s}", "op", "list_instances"), &list) == 0) {
        size_t i;
        json_t *v;
        r->instances_now = (unsigned)json_array_size(json_object_get(list, "instances"));
        r->late_now = r->steps_now = 0;
        json_array_foreach(json_object_get(list, "instances"), i, v)
        {
            r->late_now += (unsigned long long)json_integer_value(json_object_get(v, "late_steps"));
            r->steps_now += (unsigned long long)json_integer_value(json_object_get(v, "step"));
        }
        if (r->anchors[0][0])
            sweep_orphans(r, list, now_s());
        json_decref(list);
        if (r->instances_now > 0) {
            r->late_kept = r->late_now;
            r->steps_kept = r->steps_now;
        }
    }
    rig_summary ws, dds;
    rig_summarize(&r->int_ws, &ws);
    rig_summarize(&r->int_dds, &dds);
    unsigned n_alive = 0;
    for (size_t i = 0; i < r->n_a; i++)
        n_alive += !r->a[i].reaped;
    if (r->csv)
        fprintf(r->csv, "%.1f,%.2f,%.1f,%u,%u,%llu,%llu,%u,%.3f,%.3f,%.3f,%.3f,%.3f\n", t,
                have ? (double)ps.rss / 1048576.0 : NAN, cpu, have ? ps.threads : 0,
                r->instances_now, r->late_now, r->steps_now, n_alive, ws.p50 * 1e3, ws.p99 * 1e3,
                dds.p50 * 1e3, dds.p99 * 1e3, heap);
    rig_samples_clear(&r->int_ws);
    rig_samples_clear(&r->int_dds);
}

static void totals(const rig *r, soak_role role, unsigned long long *sent,
                   unsigned long long *acked, unsigned long *ids, unsigned long *replies)
{
    *sent = *acked = 0;
    *ids = *replies = 0;
    for (size_t i = 0; i < r->n_a; i++)
        if (r->a[i].role == role) {
            *sent += r->a[i].sent;
            *acked += r->a[i].acked;
            *ids += r->a[i].ids;
            *replies += r->a[i].replies;
        }
}

static void report(rig *r, int final)
{
    double t = now_s() - r->t_start;
    unsigned long long ws_sent, ws_acked, dds_sent, dds_acked;
    unsigned long ids, replies, i2, r2;
    totals(r, SOAK_WS_OPERATOR, &ws_sent, &ws_acked, &ids, &replies);
    totals(r, SOAK_DDS_CONTROLLER, &dds_sent, &dds_acked, &i2, &r2);
    /* The interval line shows this interval's latency; the summary the whole run's. */
    rig_summary ws, dds;
    rig_summarize(final ? &r->lat_ws : &r->rep_ws, &ws);
    rig_summarize(final ? &r->lat_dds : &r->rep_dds, &dds);
    rig_samples_clear(&r->rep_ws);
    rig_samples_clear(&r->rep_dds);
    unsigned long errors = 0;
    for (unsigned i = 0; i < r->n_kinds; i++)
        errors += r->kinds[i].n;
    double rss = r->have_proc ? (double)r->prev_proc.rss / 1048576.0 : NAN;
    printf("[%6.0f s] inst %u | ws cmds %llu (last applied %llu) dds cmds %llu | lost %lu | "
           "lat%s ws p50 %.2f p99 %.2f ms, dds p50 %.2f p99 %.2f ms | late %llu/%llu | "
           "rss %.1f MB heap %.2f MB cpu %.0f %% | killed %lu | errors %lu\n",
           t, r->instances_now, ws_sent, ws_acked, dds_sent, r->lost, final ? " (run)" : "",
           ws.p50 * 1e3, ws.p99 * 1e3, dds.p50 * 1e3, dds.p99 * 1e3, r->late_now, r->steps_now, rss,
           r->heap_now, r->cpu_n ? r->cpu_sum / r->cpu_n : NAN, r->killed, errors);
    if (!final) {
        fflush(stdout);
        return;
    }
    printf("\n== fieldsim-soak summary (%.0f s) ==\n", t);
    printf("actors spawned:");
    for (int i = 0; i < SOAK_N_ROLES; i++)
        printf(" %s %lu", soak_role_name((soak_role)i), r->spawned[i]);
    printf("\nfaults: sigkill %lu, storm %lu, malformed %lu, stalled %lu, lockstep-vanish %lu\n",
           r->faults[SOAK_N_ROLES], r->faults[SOAK_STORM], r->faults[SOAK_MALFORMED],
           r->faults[SOAK_STALLED], r->faults[SOAK_LOCKSTEP]);
    printf("ws commands: sent %llu, with reply asked %lu, replies %lu\n", ws_sent, ids, replies);
    printf("dds commands: sent %llu\n", dds_sent);
    printf("lost on reliable paths: %lu%s%s\n", r->lost, r->lost ? " e.g. " : "", r->lost_example);
    rig_summary q;
    rig_summarize(&r->ratio_ws, &q);
    printf("states/asked per operator: n %zu, min %.2f, median %.2f\n", q.n,
           rig_percentile(&r->ratio_ws, 0), q.p50);
    rig_summarize(&r->ratio_obs, &q);
    printf("states/asked per observer: n %zu, min %.2f, median %.2f\n", q.n,
           rig_percentile(&r->ratio_obs, 0), q.p50);
    printf("latency ws : n %zu p50 %.3f p90 %.3f p99 %.3f p99.9 %.3f max %.3f ms\n", ws.n,
           ws.p50 * 1e3, ws.p90 * 1e3, ws.p99 * 1e3, ws.p999 * 1e3, ws.max * 1e3);
    printf("latency dds: n %zu p50 %.3f p90 %.3f p99 %.3f p99.9 %.3f max %.3f ms\n", dds.n,
           dds.p50 * 1e3, dds.p90 * 1e3, dds.p99 * 1e3, dds.p999 * 1e3, dds.max * 1e3);
    printf("late steps (of the instances alive at the last sample before the end): %llu of %llu "
           "(%.2f %%)\n",
           r->late_kept, r->steps_kept,
           r->steps_kept ? 100.0 * (double)r->late_kept / (double)r->steps_kept : 0.0);
    printf("server cpu: mean %.1f %% of one core\n", r->cpu_n ? r->cpu_sum / r->cpu_n : NAN);
    printf("destroys asked again after no answer: %lu (still unanswered: %u); orphans "
           "destroyed (an actor killed before it reported its instance): %lu\n",
           r->destroys_retried, r->n_pending, r->orphans_swept);
    printf("errors by kind:%s\n", r->n_kinds ? "" : " none");
    for (unsigned i = 0; i < r->n_kinds; i++)
        printf("  %-28s %6lu  e.g. %s\n", r->kinds[i].kind, r->kinds[i].n, r->kinds[i].example);
}

/* RSS after warm-up (the whole series, continued runs included): median
 * of the first quarter and of the last quarter of its samples. 0, or -1
 * with too few samples. Medians, not the extremes: RSS moves by a page
 * or a client's buffers at a time. */
static int rss_quarters(const rig *r, double *first, double *last)
{
    const rig_samples *rss = &r->heap.rss_mb;
    size_t n = rss->n;
    *first = *last = NAN;
    if (n < 8)
        return -1;
    rig_samples a = {0}, b = {0};
    for (size_t i = 0; i < n / 4; i++)
        rig_samples_add(&a, rss->v[i]);
    for (size_t i = n - n / 4; i < n; i++)
        rig_samples_add(&b, rss->v[i]);
    *first = rig_percentile(&a, 50);
    *last = rig_percentile(&b, 50);
    rig_samples_free(&a);
    rig_samples_free(&b);
    return 0;
}

/* ---- main -------------------------------------------------------------- */

static void usage(FILE *out)
{
    fprintf(out, "usage: fieldsim-soak [--duration S] [--report S] [--fault S]\n"
                 "         [--spawn FIELDSIMD | --port P --domain N [--pid PID]] [--host H]\n"
                 "         [--ws N] [--dds N] [--observers N] [--life MIN,MAX]\n"
                 "         [--cmd-hz F] [--sub-hz F] [--csv FILE] [--no-dds]\n"
                 "         [--rss-growth F] [--rss-slack-mb M] [--rss-flat-mb M]\n"
                 "         [--trend-limit MB_PER_H]\n"
                 "         [--series FILE] [--log-dir DIR]\n");
}

static int parse(int argc, char **argv, soak_opts *o, const char **spawn_path)
{
    *o = (soak_opts){.duration_s = 120,
                     .report_s = 10,
                     .fault_s = 4,
                     .ws_operators = 4,
                     .dds_controllers = 2,
                     .observers = 4,
                     .life_min_s = 5,
                     .life_max_s = 20,
                     .cmd_hz = 50,
                     .sub_hz = 30,
                     .host = "127.0.0.1",
                     .port = 8080,
                     .rss_growth_limit = 1.5,
                     .rss_growth_slack_mb = 32,
                     .rss_flat_mb = 1.0,
                     .trend_limit_mb_h = 0.5};
    *spawn_path = NULL;
    /* getopt_long: "--opt=value" and "--opt value" both work. */
    enum {
        O_DURATION = 256,
        O_REPORT,
        O_FAULT,
        O_SPAWN,
        O_HOST,
        O_PORT,
        O_DOMAIN,
        O_PID,
        O_WS,
        O_DDS,
        O_OBSERVERS,
        O_LIFE,
        O_CMD_HZ,
        O_SUB_HZ,
        O_CSV,
        O_RSS_GROWTH,
        O_RSS_SLACK_MB,
        O_RSS_FLAT_MB,
        O_TREND_LIMIT,
        O_SERIES,
        O_LOG_DIR,
        O_NO_DDS,
        O_SELFTEST_KILL
    };
    static const struct option lopts[] = {
        {"duration", required_argument, NULL, O_DURATION},
        {"report", required_argument, NULL, O_REPORT},
        {"fault", required_argument, NULL, O_FAULT},
        {"spawn", required_argument, NULL, O_SPAWN},
        {"host", required_argument, NULL, O_HOST},
        {"port", required_argument, NULL, O_PORT},
        {"domain", required_argument, NULL, O_DOMAIN},
        {"pid", required_argument, NULL, O_PID},
        {"ws", required_argument, NULL, O_WS},
        {"dds", required_argument, NULL, O_DDS},
        {"observers", required_argument, NULL, O_OBSERVERS},
        {"life", required_argument, NULL, O_LIFE},
        {"cmd-hz", required_argument, NULL, O_CMD_HZ},
        {"sub-hz", required_argument, NULL, O_SUB_HZ},
        {"csv", required_argument, NULL, O_CSV},
        {"rss-growth", required_argument, NULL, O_RSS_GROWTH},
        {"rss-slack-mb", required_argument, NULL, O_RSS_SLACK_MB},
        {"rss-flat-mb", required_argument, NULL, O_RSS_FLAT_MB},
        {"trend-limit", required_argument, NULL, O_TREND_LIMIT},
        {"series", required_argument, NULL, O_SERIES},
        {"log-dir", required_argument, NULL, O_LOG_DIR},
        {"no-dds", no_argument, NULL, O_NO_DDS},
        {"selftest-kill-server", required_argument, NULL, O_SELFTEST_KILL},
        {NULL, 0, NULL, 0}};
    int c;
    while ((c = getopt_long(argc, argv, "", lopts, NULL)) != -1) {
        switch (c) {
        case O_DURATION:
            o->duration_s = atof(optarg);
            break;
        case O_REPORT:
            o->report_s = atof(optarg);
            break;
        case O_FAULT:
            o->fault_s = atof(optarg);
            break;
        case O_SPAWN:
            *spawn_path = optarg;
            break;
        case O_HOST:
            o->host = optarg;
            break;
        case O_PORT:
            o->port = atoi(optarg);
            break;
        case O_DOMAIN:
            o->domain = atoi(optarg);
            break;
        case O_PID:
            o->server_pid = (pid_t)atoi(optarg);
            break;
        case O_WS:
            o->ws_operators = atoi(optarg);
            break;
        case O_DDS:
            o->dds_controllers = atoi(optarg);
            break;
        case O_OBSERVERS:
            o->observers = atoi(optarg);
            break;
        case O_LIFE:
            if (sscanf(optarg, "%lf,%lf", &o->life_min_s, &o->life_max_s) != 2)
                return -1;
            break;
        case O_CMD_HZ:
            o->cmd_hz = atof(optarg);
            break;
        case O_SUB_HZ:
            o->sub_hz = atof(optarg);
            break;
        case O_CSV:
            o->csv = optarg;
            break;
        case O_RSS_GROWTH:
            o->rss_growth_limit = atof(optarg);
            break;
        case O_RSS_SLACK_MB:
            o->rss_growth_slack_mb = atof(optarg);
            break;
        case O_RSS_FLAT_MB:
            o->rss_flat_mb = atof(optarg);
            break;
        case O_TREND_LIMIT:
            o->trend_limit_mb_h = atof(optarg);
            break;
        case O_SERIES:
            o->series = optarg;
            break;
        case O_LOG_DIR:
            o->log_dir = optarg;
            break;
        case O_NO_DDS:
            o->no_dds = 1;
            break;
        case O_SELFTEST_KILL:
            g_selftest_kill_s = atof(optarg);
            break;
        default:
            return -1;
        }
    }
    if (optind < argc)
        return -1;
    if (o->duration_s <= 0 || o->duration_s > 86400 || o->report_s <= 0 || o->fault_s <= 0 ||
        o->life_min_s <= 0 || o->life_max_s < o->life_min_s || o->life_max_s > 3600 ||
        o->cmd_hz <= 0 || o->sub_hz <= 0 || o->ws_operators < 0 || o->ws_operators > 200 ||
        o->dds_controllers < 0 || o->dds_controllers > 50 || o->observers < 0 ||
        o->observers > 500 || !(o->trend_limit_mb_h > 0) || !(o->rss_flat_mb > 0))
        return -1;
    if (o->no_dds)
        o->dds_controllers = 0;
    return 0;
}

int main(int argc, char **argv)
{
    fs_cli_standard(argc, argv, "fieldsim-soak", usage);
    static rig r;
    const char *spawn_path;
    if (parse(argc, argv, &r.o, &spawn_path) != 0) {
        usage(stderr);
        return 2;
    }
    char err[256];
    r.srv.pid = -1;
    if (spawn_path) {
        static const char *const extra[] = {"--no-boot", NULL};
        char log[256];
        if (rig_log_path(r.o.log_dir, "fieldsim-soak", log, sizeof log) != 0) {
            fprintf(stderr, "fieldsim-soak: no log directory: %s\n", strerror(errno));
            return 2;
        }
        printf("fieldsim-soak: server log %s\n", log);
        if (rig_server_start(&r.srv, spawn_path, extra, log, 30, err, sizeof err) != 0) {
            fprintf(stderr, "fieldsim-soak: %s\n", err);
            return 2;
        }
        r.o.port = r.srv.port;
        r.o.domain = r.srv.domain;
        r.o.server_pid = r.srv.pid;
        r.o.host = "127.0.0.1";
        printf("fieldsim-soak: started %s (pid %d) on port %d, DDS domain %d\n", spawn_path,
               (int)r.srv.pid, r.srv.port, r.srv.domain);
    }
    int p[2];
    if (pipe(p) != 0) {
        perror("pipe");
        return 2;
    }
    r.pipe_rd = p[0];
    r.pipe_wr = p[1];
    fcntl(r.pipe_rd, F_SETFL, O_NONBLOCK);
    r.seed = (unsigned)getpid() ^ (unsigned)time(NULL);
    r.heap_now = NAN;
    rig_proc_sample who = {0};
    if (r.o.server_pid > 0)
        rig_proc_read(r.o.server_pid, &who);
    if (soak_series_open(&r.heap, r.o.series, r.o.server_pid, who.start_ticks) != 0) {
        fprintf(stderr, "fieldsim-soak: cannot write %s\n", r.o.series);
        return 2;
    }
    if (r.heap.continued)
        printf("fieldsim-soak: continuing the series in %s at %.0f s (%zu samples)\n", r.o.series,
               r.heap.t_offset, r.heap.t.n);
    if (r.o.csv) {
        r.csv = fopen(r.o.csv, "w");
        if (!r.csv) {
            fprintf(stderr, "fieldsim-soak: cannot write %s\n", r.o.csv);
            return 2;
        }
        fprintf(r.csv, "t_s,rss_mb,cpu_pct,threads,instances,late_steps,steps,actors,"
                       "ws_p50_ms,ws_p99_ms,dds_p50_ms,dds_p99_ms,heap_mb\n");
    }
    /* What was there before the run is not the rig's to sweep (sweep_orphans). */
    r.before = json_array();
    json_t *list0 = NULL;
    if (admin_call_ok(&r, json_pack("{s:s}", "op", "list_instances"), &list0) == 0) {
        size_t i;
        json_t *v;
        json_array_foreach(json_object_get(list0, "instances"), i, v)
        {
            json_t *id = json_object_get(v, "id");
            if (json_is_string(id))
                json_array_append(r.before, id);
        }
        json_decref(list0);
    }
    unsigned instances_before = (unsigned)json_array_size(r.before);
    /* Two anchor instances (one per machine) live for the whole run, for
     * the observers, the storm and the stalled reader. */
    for (int i = 0; i < 2; i++) {
        json_t *rep = NULL;
        const char *m = i ? "shovel" : "forwarder";
        if (admin_call_ok(&r, json_pack("{s:s, s:s}", "op", "create", "model", m), &rep) != 0) {
            fprintf(stderr, "fieldsim-soak: cannot create the %s anchor on %s:%d\n", m, r.o.host,
                    r.o.port);
            rig_server_stop(&r.srv, 5);
            return 2;
        }
        snprintf(r.anchors[i], sizeof r.anchors[i], "%s",
                 json_string_value(json_object_get(rep, "instance")));
        json_decref(rep);
    }
    char anchors[80];
    snprintf(anchors, sizeof anchors, "%s,%s", r.anchors[0], r.anchors[1]);
    setenv("FS_SOAK_ANCHORS", anchors, 1);
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);

    r.t_start = now_s();
    const double end = r.t_start + r.o.duration_s;
    double next_sample = r.t_start + 1, next_report = r.t_start + r.o.report_s;
    double next_fault = r.t_start + r.o.fault_s;
    unsigned fault_k = 0;
    printf("fieldsim-soak: %.0f s against %s:%d (ws %d, dds %d, observers %d; a fault every "
           "%.0f s)\n",
           r.o.duration_s, r.o.host, r.o.port, r.o.ws_operators, r.o.dds_controllers, r.o.observers,
           r.o.fault_s);
    /* The main loop: bounded by the duration; then a bounded wind-down. */
    const double hard_end = end + r.o.life_max_s + WIND_DOWN_S + 30;
    for (;;) {
        double now = now_s();
        int running = now < end && !g_stop;
        read_lines(&r);
        if (g_selftest_kill_s > 0 && now - r.t_start >= g_selftest_kill_s && r.srv.pid > 0) {
            kill(r.srv.pid, SIGKILL);
            g_selftest_kill_s = 0;
        }
        reap(&r);
        if (!server_alive(&r)) {
            r.server_died = 1;
            break;
        }
        for (size_t i = 0; i < r.n_a; i++) {
            actor *a = &r.a[i];
            if (a->kill_at > 0 && now >= a->kill_at && !a->reaped) {
                a->killed = 1;
                a->kill_at = 0;
                kill(a->pid, SIGKILL);
            }
            if (a->check_at > 0 && now >= a->check_at)
                check_lockstep(&r, a);
        }
        if (running) {
            int budget = 2; /* spawns per tick: replacements, not a burst */
            for (; budget > 0 && alive(&r, SOAK_WS_OPERATOR) < (unsigned)r.o.ws_operators; budget--)
                spawn(&r, SOAK_WS_OPERATOR, rand_life(&r));
            for (; budget > 0 && alive(&r, SOAK_DDS_CONTROLLER) < (unsigned)r.o.dds_controllers;
                 budget--)
                spawn(&r, SOAK_DDS_CONTROLLER, rand_life(&r));
            for (; budget > 0 && alive(&r, SOAK_OBSERVER) < (unsigned)r.o.observers; budget--)
                spawn(&r, SOAK_OBSERVER, rand_life(&r));
            if (now >= next_fault) {
                fault(&r, fault_k++);
                next_fault += r.o.fault_s;
            }
        } else {
            int pending = 0;
            for (size_t i = 0; i < r.n_a; i++)
                pending |= !r.a[i].reaped || r.a[i].check_at > 0;
            if (!pending)
                break;
            if (now > hard_end || g_stop > 1) {
                for (size_t i = 0; i < r.n_a; i++)
                    if (!r.a[i].reaped) {
                        count_kind(&r, "straggler", soak_role_name(r.a[i].role));
                        r.a[i].killed = 1;
                        kill(r.a[i].pid, SIGKILL);
                    }
                nap(0.2);
                reap(&r);
                break;
            }
            if (g_stop == 1) { /* Ctrl-C: end the actors now */
                for (size_t i = 0; i < r.n_a; i++)
                    if (!r.a[i].reaped) {
                        r.a[i].killed = 1;
                        kill(r.a[i].pid, SIGKILL);
                    }
                g_stop = 2;
            }
        }
        if (now >= next_sample) {
            sample(&r);
            next_sample += 1;
        }
        if (now >= next_report) {
            report(&r, 0);
            next_report += r.o.report_s;
        }
        nap(0.05);
    }
    /* Normally none are left; after a dead server, end them now. */
    for (size_t i = 0; i < r.n_a; i++)
        if (!r.a[i].reaped) {
            r.a[i].killed = 1;
            kill(r.a[i].pid, SIGKILL);
        }
    nap(0.2);
    read_lines(&r);
    reap(&r);
    if (server_alive(&r)) {
        for (int k = 0; k < 10 && r.n_pending; k++) /* the last unanswered destroys */
            retry_destroys(&r);
        for (int i = 0; i < 2; i++)
            admin_call_ok(&r, json_pack("{s:s, s:s}", "op", "destroy", "instance", r.anchors[i]),
                          NULL);
        sample(&r);
        /* Every instance the rig made was destroyed: the list is back to
         * what it was before the run. */
        unsigned after = count_instances(&r);
        if (after > instances_before) {
            char what[96];
            snprintf(what, sizeof what, "%u instances listed after the run, %u before", after,
                     instances_before);
            count_kind(&r, "instances_left", what);
        }
    }
    report(&r, 1);
    /* RSS: flat within --rss-flat-mb (last-quarter median over the
     * first-quarter one), and a coarse bound on unbounded growth. */
    double first, last;
    int have_rss = rss_quarters(&r, &first, &last) == 0;
    int rss_grew = have_rss && last > first * r.o.rss_growth_limit + r.o.rss_growth_slack_mb;
    int rss_not_flat = have_rss && last - first > r.o.rss_flat_mb;
    const double per_h = 3600.0, limit_per_s = r.o.trend_limit_mb_h / per_h;
    rig_trend_fit rf;
    int have_rss_trend = rig_trend(r.heap.t.v, r.heap.rss_mb.v, r.heap.rss_mb.n,
                                   rig_trend_windows(r.heap.rss_mb.n), &rf) == 0;
    if (have_rss)
        printf("server rss after warm-up: first quarter median %.2f MB, last quarter median %.2f "
               "MB: %+.2f MB (flat within %.2f MB%s); trend %+.2f +- %.2f MB/h\n",
               first, last, last - first, r.o.rss_flat_mb, rss_not_flat ? ": NOT flat" : "",
               have_rss_trend ? rf.slope * per_h : NAN,
               have_rss_trend && !isnan(rf.slope_se) ? rf.slope_se * per_h : NAN);
    else
        printf("server rss after warm-up: too few samples (%zu)\n", r.heap.rss_mb.n);
    /* The verdict on growth: the allocator's own bytes, window medians
     * (rig_trend.h), failing only on a trend above the limit with
     * confidence (slope less three standard errors), so a short run's
     * client-by-client steps do not fail it and a long run's slow leak
     * does. Whether the run also shows the trend BELOW the limit (slope
     * plus three standard errors under it) is said, not judged: a short
     * run cannot, however flat the heap. */
    rig_trend_fit tf;
    int have_trend = rig_trend(r.heap.t.v, r.heap.heap_mb.v, r.heap.t.n,
                               rig_trend_windows(r.heap.t.n), &tf) == 0;
    int heap_grew = have_trend && rig_trend_exceeds(&tf, limit_per_s, 3);
    if (have_trend) {
        double se = isnan(tf.slope_se) ? 0 : tf.slope_se;
        double lo = (tf.slope - 3 * se) * per_h, hi = (tf.slope + 3 * se) * per_h;
        printf("server heap after warm-up (allocator-owned, %zu samples over %.0f s%s): trend "
               "%+.3f +- %.3f MB/h over %u windows, 3-SE band [%+.3f, %+.3f] (limit %.2f MB/h: "
               "%s)\n",
               r.heap.t.n, r.heap.t.v[r.heap.t.n - 1] - r.heap.t.v[0],
               r.heap.continued ? ", a continued series" : "", tf.slope * per_h, se * per_h,
               tf.windows, lo, hi, r.o.trend_limit_mb_h,
               heap_grew                   ? "growth above it shown"
               : hi < r.o.trend_limit_mb_h ? "shown below it"
                                           : "not shown either way; run longer");
    } else
        printf("server heap after warm-up: too few samples for a trend (%zu; is /metrics "
               "reachable?)\n",
               r.heap.t.n);
    int fail = 0;
    if (r.server_died) {
        printf("FAIL: the server died\n");
        fail = 1;
    }
    if (r.lost) {
        printf("FAIL: %lu commands/replies lost on reliable paths\n", r.lost);
        fail = 1;
    }
    if (rss_grew) {
        printf("FAIL: server memory grew without bound\n");
        fail = 1;
    }
    if (rss_not_flat) {
        printf("FAIL: the server's RSS after warm-up rose by more than %.2f MB\n", r.o.rss_flat_mb);
        fail = 1;
    }
    if (heap_grew) {
        printf("FAIL: the server's heap grew by more than %.2f MB/h\n", r.o.trend_limit_mb_h);
        fail = 1;
    }
    if (kind_n(&r, "malformed_") || kind_n(&r, "lockstep_stuck") || kind_n(&r, "instances_left")) {
        printf("FAIL: a malformed message was accepted/unanswered, a lock-step instance "
               "stayed stuck, or instances were left behind\n");
        fail = 1;
    }
    if (!fail)
        printf("PASS\n");
    if (r.csv)
        fclose(r.csv);
    soak_series_close(&r.heap);
    json_decref(r.before);
    fs_gwc_close(r.admin);
    if (r.srv.pid > 0) {
        int rc = rig_server_stop(&r.srv, 10);
        if (rc != 0) {
            printf("FAIL: the server did not stop cleanly (status %d)\n", rc);
            fail = 1;
        }
    }
    return fail;
}
