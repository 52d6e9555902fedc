/* latency.c — fieldsim-latency, the latency rig: command-to-state latency
 * for 1..N concurrent controllers over the WebSocket gateway (--ws, the
 * default; this file) or DDS (--dds, latency_dds.c), as a table and CSV.
 *
 *   fieldsim-latency [--ws | --dds] [--domain N] [--host H]
 *                    [--port P | --spawn FIELDSIMD]
 *                    [--clients 1,10,100] [--commands N] [--hz F]
 *                    [--machine forwarder|shovel] [--publish-hz F]
 *                    [--sub-rate F] [--timeout S] [--load K]
 *                    [--csv SUMMARY.csv] [--samples SAMPLES.csv] [--log-dir DIR]
 *                    [--hops FILE] [--thread-per-client] [--server-arg ARG]...
 *                    [--echo]
 *
 * For each entry of --clients, that many controllers each open their own
 * connection, create their own instance, take its lease and subscribe to
 * it; then all start together and each sends --commands commands at --hz
 * (neutral axes, so the machine stays put), timing each from just before the
 * send to the first state message whose "seq" (last command applied) is at
 * least the one sent. A command with no such state within --timeout is
 * counted lost. The latency therefore includes waiting for the next step
 * boundary and for the gateway's next delivery at the subscription rate.
 * Sends are spaced 1/hz plus a random 0..1 ms, so the wait for the step
 * boundary is sampled uniformly.
 * Over WebSocket one thread drives every controller with an event loop
 * (latency_loop.c: the rig's own threads would otherwise queue for the
 * cores beside the server's and their wait would count as the server's);
 * --thread-per-client gives each controller its own thread instead (the
 * rig before, for comparison). Over DDS each controller has a thread.
 * --dds: the controllers share one DDS participant; states arrive by
 * callback (timed there); --sub-rate does not apply (DDS state comes at the
 * instance's publication rate). Without --spawn the rig drives the servers
 * already on --domain (DDS) or at --host/--port (WebSocket). A spawned
 * server logs to --log-dir/fieldsim-latency.server.log (default: a new
 * temporary directory); the path is printed on stderr. --server-arg ARG
 * (repeatable) passes ARG on to the spawned fieldsimd (e.g.
 * --server-arg=--io-rt-priority=20).
 * --load K creates K more instances (forwarders and shovels alternately,
 * 50 Hz publication) through the same transport for the whole run, so the
 * figures are taken on a loaded server.
 * Over WebSocket the rig learns the machine's fields from list_models (it
 * subscribes to the first state field only, to keep messages small, and
 * commands by an empty field set, i.e. the instance's hold): it links no
 * model code for that transport.
 *
 * --echo (WebSocket, with --port): the floor, measured the same way. The
 * same controllers, schedule, event loop and command frames, against a plain
 * WebSocket echo server (subprotocol "echo", such as the tests' lws_echo)
 * instead of the gateway: each command is timed to its own echo (the frame
 * that comes back with its "seq"). What the gateway, the engine and a step
 * boundary add is the difference between the two figures at the same client
 * count; the rig's own cost (its thread waking for a frame, parsing it) and
 * the loopback are in both.
 *
 * --hops FILE (WebSocket): a per-hop breakdown of every run's commands from
 * the server's trace (latency_hops.c); with --spawn the rig starts its
 * server with --trace-hops FILE, else the server must have been started so.
 *
 * Exit status: 0 when every command was seen applied, 1 when some were
 * lost, 2 on usage or set-up errors.
 */
#include <errno.h>
#include <getopt.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_cli.h"
#include "gwc.h"
#include "latency_rig.h"
#include "rig_server.h"
#include "rig_stats.h"

static void on_msg(void *user, const json_t *m)
{
    ctl *c = user;
    const char *type = json_string_value(json_object_get(m, "type"));
    if (!type || strcmp(type, "state") != 0)
        return;
    const char *inst = json_string_value(json_object_get(m, "instance"));
    json_int_t seq = json_integer_value(json_object_get(m, "seq"));
    if (inst && strcmp(inst, c->instance) == 0 && (uint64_t)seq > atomic_load(&c->seen_seq))
        atomic_store(&c->seen_seq, (uint64_t)seq);
}

/* --echo: one frame from the echo server, our own command coming back. */
static void on_echo(ctl *c, const char *text, size_t len)
{
    json_t *m = json_loadb(text, len, 0, NULL);
    json_int_t seq = json_integer_value(json_object_get(m, "seq"));
    if ((uint64_t)seq > atomic_load(&c->seen_seq))
        atomic_store(&c->seen_seq, (uint64_t)seq);
    json_decref(m);
}

static void note_error(run_shared *sh, const char *what)
{
    pthread_mutex_lock(&sh->lock);
    sh->setup_failed++;
    if (!sh->first_error[0])
        snprintf(sh->first_error, sizeof sh->first_error, "%s", what);
    pthread_mutex_unlock(&sh->lock);
}

static void sleep_until(double t)
{
    double now = fs_wsc_now();
    if (t <= now)
        return;
    double d = t - now;
    struct timespec ts = {(time_t)d, (long)((d - (double)(time_t)d) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

int lat_ws_setup(ctl *c)
{
    const opts *o = c->sh->o;
    char err[256], opt[128], fields[80];
    fs_gwc_model model;
    if (o->echo) {
        c->echo_ws = fs_wsc_open(o->host, o->port, "/", "echo", 5, err, sizeof err);
        if (!c->echo_ws)
            goto bad;
        snprintf(c->instance, sizeof c->instance, "echo-%d", c->index);
        return 0;
    }
    c->g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
    if (!c->g)
        goto bad;
    fs_gwc_on_message(c->g, on_msg, c);
    /* The echo ("seq") comes with every state; one field keeps it small. */
    if (fs_gwc_model_fields(c->g, o->machine, &model, 5, err, sizeof err))
        goto bad;
    snprintf(fields, sizeof fields, "[\"%s\"]", model.n_state ? model.state[0].name : "");
    snprintf(opt, sizeof opt, "{\"publish_hz\": %g}", o->publish_hz);
    if (fs_gwc_create(c->g, o->machine, NULL, opt, c->instance, sizeof c->instance, 5, err,
                      sizeof err) ||
        fs_gwc_simple(c->g, "take_control", c->instance, 5, err, sizeof err) ||
        fs_gwc_subscribe(c->g, c->instance, o->sub_rate, model.n_state ? fields : "[]", 5, err,
                         sizeof err))
        goto bad;
    return 0;
bad:
    note_error(c->sh, err);
    return -1;
}

/* The send schedule (both WebSocket rigs and DDS): the controllers are
 * spread over one period so they do not all send in the same millisecond
 * (which would measure a burst, not N clients), and each interval is 1/hz
 * plus a random 0..1 ms: 50 Hz is a multiple of the 1 kHz step clock, and a
 * fixed interval would sample one wait for the step boundary over and over. */
double lat_first_send(ctl *c, double start)
{
    c->rnd = 2654435761u * (unsigned)(c->index + 1);
    return start + (1.0 / c->sh->o->hz) * (double)(c->index % 97) / 97.0;
}

double lat_next_send(ctl *c, double t_prev)
{
    return t_prev + 1.0 / c->sh->o->hz + 0.001 * (double)(rand_r(&c->rnd) % 1000) / 1000.0;
}

int lat_ws_send(ctl *c, uint64_t seq)
{
    /* No fields: the command is the instance's hold (docs/protocol.md),
     * whatever the machine; latency does not depend on what is sent. */
    json_t *cmd = json_pack("{s:s, s:s, s:I, s:{}}", "op", "command", "instance", c->instance,
                            "seq", (json_int_t)seq, "fields");
    if (!c->echo_ws)
        return fs_gwc_send(c->g, cmd);
    /* the same frame as to the gateway (fs_gwc_send's encoding) */
    char *text = cmd ? json_dumps(cmd, JSON_COMPACT) : NULL;
    json_decref(cmd);
    int rc = text ? fs_wsc_send_text(c->echo_ws, text, strlen(text)) : -1;
    free(text);
    return rc;
}

int lat_ws_fd(const ctl *c)
{
    if (c->echo_ws)
        return fs_wsc_fd(c->echo_ws);
    return c->g ? fs_wsc_fd(fs_gwc_ws(c->g)) : -1;
}

int lat_ws_poll(ctl *c)
{
    if (!c->echo_ws)
        return fs_gwc_poll(c->g, 0);
    const char *msg;
    size_t len;
    int rc, n = 0;
    while ((rc = fs_wsc_recv(c->echo_ws, 0, &msg, &len)) == 1) {
        on_echo(c, msg, len);
        n++;
    }
    return rc < 0 ? -1 : n;
}

void lat_ws_close(ctl *c)
{
    fs_wsc_close(c->echo_ws);
    c->echo_ws = NULL;
    fs_gwc_close(c->g);
    c->g = NULL;
}

static void *controller(void *arg)
{
    ctl *c = arg;
    run_shared *sh = c->sh;
    const opts *o = sh->o;
    char err[256] = "";
    /* One set-up at a time: 100 connections opened at once are more than
     * the gateway lets wait for their hello (limits.max_unauthenticated, 64
     * by default: the rest are closed 1013). The runs start together. */
    pthread_mutex_lock(&sh->setup_lock);
    int ok = (o->dds ? lat_dds_setup(c, err, sizeof err) : lat_ws_setup(c)) == 0;
    pthread_mutex_unlock(&sh->setup_lock);
    if (!ok && o->dds)
        note_error(sh, err);
    pthread_barrier_wait(&sh->start);
    if (!ok)
        return NULL;
    rig_samples mine = {0};
    unsigned lost = 0;
    double t_next = lat_first_send(c, fs_wsc_now());
    uint64_t seq = 0;
    for (int k = 0; k < o->commands; k++) {
        sleep_until(t_next);
        t_next = lat_next_send(c, t_next);
        seq++;
        if (o->dds) {
            atomic_store(&c->pending, seq);
            double t0 = fs_wsc_now();
            if (lat_dds_send(c, seq) != 0) {
                lost += (unsigned)(o->commands - k);
                break;
            }
            double deadline = t0 + o->timeout;
            lat_dds_wait(c, deadline);
            int64_t ts = atomic_load(&c->t_seen_ns);
            if (atomic_load(&c->seen_seq) >= seq)
                rig_samples_add(&mine, 1e-9 * (double)ts - t0);
            else
                lost++;
            continue;
        }
        double t0 = fs_wsc_now();
        if (lat_ws_send(c, seq) != 0) {
            lost += (unsigned)(o->commands - k);
            break;
        }
        double deadline = t0 + o->timeout;
        while (atomic_load(&c->seen_seq) < seq && fs_wsc_now() < deadline)
            if (fs_gwc_poll(c->g, deadline - fs_wsc_now()) < 0)
                break;
        if (atomic_load(&c->seen_seq) >= seq) {
            double t1 = fs_wsc_now();
            rig_samples_add(&mine, t1 - t0);
            if (o->hops)
                lat_hops_note(c, seq, t0, t1);
        } else {
            lost++;
        }
    }
    if (o->dds)
        lat_dds_teardown(c);
    else
        fs_gwc_simple(c->g, "destroy", c->instance, 5, err, sizeof err);
    pthread_mutex_lock(&sh->lock);
    rig_samples_merge(&sh->lat, &mine);
    sh->lost += lost;
    pthread_mutex_unlock(&sh->lock);
    rig_samples_free(&mine);
    return NULL;
}

/* --load over WebSocket: one more connection creates the background
 * instances (forwarders and shovels alternately, 50 Hz publication) and
 * destroys them at the end. */
typedef struct ws_load {
    fs_gwc *g;
    char (*ids)[64];
    int n;
} ws_load;

static int ws_load_start(ws_load *l, const opts *o, char *err, size_t errlen)
{
    *l = (ws_load){0};
    if (o->load == 0)
        return 0;
    l->g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, errlen);
    l->ids = calloc((size_t)o->load, sizeof *l->ids);
    if (!l->g || !l->ids)
        return -1;
    for (int i = 0; i < o->load; i++) {
        if (fs_gwc_create(l->g, i % 2 ? "shovel" : "forwarder", NULL, "{\"publish_hz\": 50}",
                          l->ids[i], sizeof l->ids[i], 10, err, errlen))
            return -1;
        l->n++;
    }
    return 0;
}

static void ws_load_stop(ws_load *l)
{
    char err[128];
    for (int i = 0; i < l->n; i++)
        fs_gwc_simple(l->g, "destroy", l->ids[i], 5, err, sizeof err);
    if (l->g)
        fs_gwc_close(l->g);
    free(l->ids);
}

static int parse_list(const char *s, int *out, int cap)
{
    int n = 0;
    char *end;
    while (*s && n < cap) {
        long v = strtol(s, &end, 10);
        if (end == s || v < 1 || v > MAX_CLIENTS)
            return -1;
        out[n++] = (int)v;
        s = *end == ',' ? end + 1 : end;
        if (*end && *end != ',')
            return -1;
    }
    return n;
}

static void usage(FILE *out)
{
    fprintf(out, "usage: fieldsim-latency [--ws | --dds] [--domain N] [--host H] [--port P | "
                 "--spawn FIELDSIMD]\n"
                 "         [--clients 1,10,100] [--commands N] [--hz F] [--machine M]\n"
                 "         [--publish-hz F] [--sub-rate F] [--timeout S] [--load K]\n"
                 "         [--csv SUMMARY.csv] [--samples SAMPLES.csv] [--log-dir DIR]\n"
                 "         [--hops FILE] [--thread-per-client] [--server-arg ARG]...\n"
                 "         [--echo]   (the floor: --port of a WebSocket echo server)\n");
}

static int parse_args(int argc, char **argv, opts *o)
{
    *o = (opts){.host = "127.0.0.1",
                .port = 8080,
                .machine = "forwarder",
                .commands = 200,
                .hz = 50,
                .publish_hz = 50,
                .sub_rate = 50,
                .timeout = 1.0};
    o->clients[0] = 1;
    o->n_runs = 1;
    /* getopt_long: "--opt=value" and "--opt value" both work. */
    enum {
        O_HOST = 256,
        O_PORT,
        O_SPAWN,
        O_LOG_DIR,
        O_MACHINE,
        O_CSV,
        O_SAMPLES,
        O_COMMANDS,
        O_HZ,
        O_PUBLISH_HZ,
        O_SUB_RATE,
        O_DDS,
        O_WS,
        O_LOAD,
        O_DOMAIN,
        O_TIMEOUT,
        O_CLIENTS,
        O_HOPS,
        O_THREAD_PER_CLIENT,
        O_SERVER_ARG,
        O_ECHO
    };
    static const struct option lopts[] = {
        {"host", required_argument, NULL, O_HOST},
        {"port", required_argument, NULL, O_PORT},
        {"spawn", required_argument, NULL, O_SPAWN},
        {"log-dir", required_argument, NULL, O_LOG_DIR},
        {"machine", required_argument, NULL, O_MACHINE},
        {"csv", required_argument, NULL, O_CSV},
        {"samples", required_argument, NULL, O_SAMPLES},
        {"commands", required_argument, NULL, O_COMMANDS},
        {"hz", required_argument, NULL, O_HZ},
        {"publish-hz", required_argument, NULL, O_PUBLISH_HZ},
        {"sub-rate", required_argument, NULL, O_SUB_RATE},
        {"dds", no_argument, NULL, O_DDS},
        {"ws", no_argument, NULL, O_WS},
        {"load", required_argument, NULL, O_LOAD},
        {"domain", required_argument, NULL, O_DOMAIN},
        {"timeout", required_argument, NULL, O_TIMEOUT},
        {"clients", required_argument, NULL, O_CLIENTS},
        {"hops", required_argument, NULL, O_HOPS},
        {"thread-per-client", no_argument, NULL, O_THREAD_PER_CLIENT},
        {"server-arg", required_argument, NULL, O_SERVER_ARG},
        {"echo", no_argument, NULL, O_ECHO},
        {NULL, 0, NULL, 0}};
    int c;
    while ((c = getopt_long(argc, argv, "", lopts, NULL)) != -1) {
        switch (c) {
        case O_HOST:
            o->host = optarg;
            break;
        case O_PORT:
            o->port = atoi(optarg);
            break;
        case O_SPAWN:
            o->spawn = optarg;
            break;
        case O_LOG_DIR:
            o->log_dir = optarg;
            break;
        case O_MACHINE:
            o->machine = optarg;
            break;
        case O_CSV:
            o->csv = optarg;
            break;
        case O_SAMPLES:
            o->samples_csv = optarg;
            break;
        case O_COMMANDS:
            o->commands = atoi(optarg);
            break;
        case O_HZ:
            o->hz = atof(optarg);
            break;
        case O_PUBLISH_HZ:
            o->publish_hz = atof(optarg);
            break;
        case O_SUB_RATE:
            o->sub_rate = atof(optarg);
            break;
        case O_DDS:
            o->dds = 1;
            break;
        case O_WS:
            o->dds = 0;
            break;
        case O_LOAD:
            o->load = atoi(optarg);
            break;
        case O_DOMAIN:
            o->domain = atoi(optarg);
            break;
        case O_TIMEOUT:
            o->timeout = atof(optarg);
            break;
        case O_HOPS:
            o->hops = optarg;
            break;
        case O_THREAD_PER_CLIENT:
            o->thread_per_client = 1;
            break;
        case O_ECHO:
            o->echo = 1;
            break;
        case O_SERVER_ARG:
            if (o->n_server_args == MAX_SERVER_ARGS)
                return -1;
            o->server_args[o->n_server_args++] = optarg;
            break;
        case O_CLIENTS:
            o->n_runs = parse_list(optarg, o->clients, MAX_RUNS);
            if (o->n_runs <= 0)
                return -1;
            break;
        default:
            return -1;
        }
    }
    if (optind < argc)
        return -1;
    if (o->commands < 1 || o->hz <= 0 || o->timeout <= 0 || o->port <= 0 || o->load < 0 ||
        o->load > 10000 || (o->hops && o->dds))
        return -1;
    /* the echo server has no instances, no trace and no fieldsimd to spawn */
    if (o->echo && (o->dds || o->spawn || o->load || o->hops || o->thread_per_client))
        return -1;
    return 0;
}

int main(int argc, char **argv)
{
    fs_cli_standard(argc, argv, "fieldsim-latency", usage);
    opts o;
    if (parse_args(argc, argv, &o) != 0) {
        usage(stderr);
        return 2;
    }
    rig_server srv = {.pid = -1};
    char err[256];
    if (o.spawn) {
        const char *extra[4 + MAX_SERVER_ARGS] = {"--no-boot"};
        int ne = 1;
        if (o.hops) {
            extra[ne++] = "--trace-hops";
            extra[ne++] = o.hops;
        }
        for (int i = 0; i < o.n_server_args; i++)
            extra[ne++] = o.server_args[i];
        char log[256];
        if (rig_log_path(o.log_dir, "fieldsim-latency", log, sizeof log) != 0) {
            fprintf(stderr, "fieldsim-latency: no log directory: %s\n", strerror(errno));
            return 2;
        }
        fprintf(stderr, "fieldsim-latency: server log %s\n", log);
        if (rig_server_start(&srv, o.spawn, extra, log, 20, err, sizeof err) != 0) {
            fprintf(stderr, "fieldsim-latency: %s\n", err);
            return 2;
        }
        o.port = srv.port;
        o.domain = srv.domain;
        o.host = "127.0.0.1";
    }
    FILE *csv = o.csv ? fopen(o.csv, "w") : NULL;
    FILE *samples = o.samples_csv ? fopen(o.samples_csv, "w") : NULL;
    if ((o.csv && !csv) || (o.samples_csv && !samples)) {
        fprintf(stderr, "fieldsim-latency: cannot write the CSV files\n");
        return 2;
    }
    if (csv)
        fprintf(csv, "transport,machine,clients,hz,publish_hz,sub_rate,commands,lost,mean_us,"
                     "p50_us,p90_us,p99_us,p999_us,max_us\n");
    if (samples)
        fprintf(samples, "transport,clients,latency_us\n");
    const char *tname = o.dds ? "dds" : o.echo ? "ws-echo" : "ws";
    char sub[64] = "";
    if (!o.dds)
        snprintf(sub, sizeof sub, ", subscription %g Hz%s", o.sub_rate,
                 o.sub_rate == 0 ? " (every publication)" : "");
    if (o.echo)
        printf("WebSocket echo floor (the same controllers and command frames to a plain echo "
               "server), %d commands per controller at %g Hz; rig: one event loop\n",
               o.commands, o.hz);
    else
        printf("%s command-to-state latency, %s, %d commands per controller at %g Hz, "
               "publish %g Hz%s; rig: %s\n",
               o.dds ? "DDS" : "WebSocket", o.machine, o.commands, o.hz, o.publish_hz, sub,
               o.dds || o.thread_per_client ? "a thread per controller" : "one event loop");
    printf("%8s %8s %6s %9s %9s %9s %9s %9s %9s\n", "clients", "samples", "lost", "mean_ms",
           "p50_ms", "p90_ms", "p99_ms", "p99.9_ms", "max_ms");
    int status = 0;
    ws_load wl = {0};
    if (o.load > 0) {
        int rc = o.dds ? lat_dds_init(&o, err, sizeof err) || lat_dds_load(o.load, err, sizeof err)
                       : ws_load_start(&wl, &o, err, sizeof err);
        if (rc != 0) {
            fprintf(stderr, "fieldsim-latency: --load: %s\n", err);
            ws_load_stop(&wl);
            if (o.dds)
                lat_dds_fini();
            if (srv.pid > 0)
                rig_server_stop(&srv, 5);
            return 2;
        }
        printf("with %d more instance(s) on the server (forwarders and shovels, 50 Hz)\n", o.load);
    }
    ctl *kept[MAX_RUNS];
    int n_kept = 0;
    for (int r = 0; r < o.n_runs; r++) {
        int n = o.clients[r];
        run_shared sh = {.o = &o};
        pthread_mutex_init(&sh.lock, NULL);
        pthread_mutex_init(&sh.setup_lock, NULL);
        pthread_barrier_init(&sh.start, NULL, (unsigned)n);
        ctl *cs = calloc((size_t)n, sizeof *cs);
        pthread_t *th = calloc((size_t)n, sizeof *th);
        for (int i = 0; i < n; i++) {
            cs[i].sh = &sh;
            cs[i].index = i;
        }
        if (o.dds && lat_dds_init(&o, err, sizeof err) != 0) {
            fprintf(stderr, "fieldsim-latency: %s\n", err);
            status = 2;
            free(cs);
            free(th);
            break;
        }
        if (!o.dds && !o.thread_per_client) {
            for (int i = 0; i < n; i++)
                if (lat_ws_setup(&cs[i]) != 0)
                    lat_ws_close(&cs[i]);
            if (lat_ws_loop(&sh, cs, n, err, sizeof err) != 0) {
                fprintf(stderr, "fieldsim-latency: %s\n", err);
                status = 2;
            }
            for (int i = 0; i < n; i++) {
                char derr[128];
                if (cs[i].g)
                    fs_gwc_simple(cs[i].g, "destroy", cs[i].instance, 5, derr, sizeof derr);
                lat_ws_close(&cs[i]);
            }
        } else {
            for (int i = 0; i < n; i++)
                pthread_create(&th[i], NULL, controller, &cs[i]);
            for (int i = 0; i < n; i++) {
                pthread_join(th[i], NULL);
                if (!o.dds)
                    fs_gwc_close(cs[i].g);
            }
        }
        if (sh.setup_failed) {
            fprintf(stderr, "fieldsim-latency: %u of %d controllers failed to set up: %s\n",
                    sh.setup_failed, n, sh.first_error);
            status = 1;
        }
        rig_summary s;
        rig_summarize(&sh.lat, &s);
        printf("%8d %8zu %6u %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f\n", n, s.n, sh.lost, s.mean * 1e3,
               s.p50 * 1e3, s.p90 * 1e3, s.p99 * 1e3, s.p999 * 1e3, s.max * 1e3);
        fflush(stdout);
        if (csv)
            fprintf(csv, "%s,%s,%d,%g,%g,%g,%d,%u,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f\n", tname,
                    o.machine, n, o.hz, o.publish_hz, o.sub_rate, o.commands, sh.lost, s.mean * 1e6,
                    s.p50 * 1e6, s.p90 * 1e6, s.p99 * 1e6, s.p999 * 1e6, s.max * 1e6);
        if (samples)
            for (size_t i = 0; i < sh.lat.n; i++)
                fprintf(samples, "%s,%d,%.1f\n", tname, n, sh.lat.v[i] * 1e6);
        if (sh.lost)
            status = 1;
        rig_samples_free(&sh.lat);
        pthread_barrier_destroy(&sh.start);
        pthread_mutex_destroy(&sh.lock);
        pthread_mutex_destroy(&sh.setup_lock);
        /* DDS: the state callback may still hold a pointer into cs until
         * the participant is gone; keep the controllers until then. */
        if (o.dds) {
            kept[n_kept++] = cs;
        } else {
            if (o.hops) {
                /* the server flushes its trace about once a second */
                struct timespec ts = {1, 500000000};
                nanosleep(&ts, NULL);
                if (lat_hops_report(o.hops, n, cs, n) != 0)
                    status = status ? status : 2;
            }
            for (int i = 0; i < n; i++)
                free(cs[i].hops);
            free(cs);
        }
        free(th);
    }
    if (csv)
        fclose(csv);
    if (samples)
        fclose(samples);
    if (o.dds) {
        lat_dds_unload();
        lat_dds_fini();
    } else {
        ws_load_stop(&wl);
    }
    for (int i = 0; i < n_kept; i++)
        free(kept[i]);
    if (srv.pid > 0)
        rig_server_stop(&srv, 5);
    return status;
}
