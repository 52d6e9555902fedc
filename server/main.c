/* main.c — fieldsimd: the simulation host.
 *
 *   fieldsimd [--config FILE] [--domain N] [--server-id N] [--workers N]
 *             [--no-dds] [--no-gateway] [--gateway-only] [--port N] [--bind ADDR]
 *             [--metrics-port N] [--log-level L] [--print-config] [--help] [--version]
 * (the options: fieldsimd_opts.c)
 *
 * Starts the engine, creates the instances listed in the configuration
 * (the embedded config/fieldsimd.json by default), joins the DDS domain and
 * (when built and configured) starts the WebSocket gateway, then runs until
 * SIGINT/SIGTERM and shuts down in reverse order. With --gateway-only there
 * is no local engine: the gateway drives the servers of the DDS domain.
 * A bad configuration or flag is a one-line error and exit status 2. SIGHUP
 * re-reads --config and reloads the gateway's tokens and TLS certificate.
 */
#include <errno.h>
#include <malloc.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "config.h"
#include "fieldsimd_opts.h"
#include "engine.h"
#include "holdlog.h"
#include "recorder.h"
#include "catalog.h"
#include "fs_paths.h"
#include "live.h"
#ifdef FS_HAVE_DDS
#include "dds_client.h"
#include "dds_server.h"
#endif
#ifdef FS_HAVE_GATEWAY
#include "gateway.h"
#endif

static volatile sig_atomic_t g_stop, g_reload;

static void on_signal(int sig)
{
    if (sig == SIGHUP)
        g_reload = 1;
    else
        g_stop = 1;
}

/* glibc keeps what is freed in its arenas and gives memory back to the
 * system only from the top of a heap, so under clients coming and going the
 * free holes between live blocks (about 8 MB of free space beside 10 MB in
 * use, measured under a soak) are touched one after another and the
 * resident set creeps up while the heap in use stays flat (+2 MB of RSS in
 * 25 minutes). The main thread, otherwise asleep, hands the whole free pages
 * back every HEAP_TRIM_PERIOD_S (malloc_trim: MADV_DONTNEED on the free
 * pages inside every arena; measured under a soak: -3.2 MB of RSS at once).
 * It takes each arena's lock for that arena's walk, so a thread allocating
 * meanwhile may wait that long: a few milliseconds at most (docs/deploy.md,
 * Memory). DEFAULT (proposed): often enough that RSS stays within a few
 * hundred KB of its floor, rarely enough to cost nothing measurable. */
#define HEAP_TRIM_PERIOD_S 30

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void trim_heap(int log_level)
{
    double t0 = mono_s();
    int released = malloc_trim(0);
    if (log_level >= FIELDSIMD_LOG_DEBUG)
        fprintf(stderr, "fieldsimd: heap trim %s memory in %.2f ms\n",
                released ? "released" : "found no", 1e3 * (mono_s() - t0));
}

typedef fieldsimd_opts opts;

/* Create the configured instances. Returns 0 or -1 (reason printed). */
#ifndef FS_HAVE_DDS
typedef struct fs_dds_server fs_dds_server; /* never created in this build */
#endif

static int boot_instances(const fs_config *cfg, fs_engine *e, fs_dds_server *dds, int embedded)
{
    for (unsigned b = 0; b < cfg->n_boot; b++) {
        const fs_config_boot *bi = &cfg->boot[b];
        const fs_model *model = fs_catalog_find(bi->machine);
        if (!model && embedded) {
            /* a build without that model still runs its default config */
            fprintf(stderr, "fieldsimd: note: machine \"%s\" not in this build; skipped\n",
                    bi->machine);
            continue;
        }
        if (!model) {
            fprintf(stderr, "fieldsimd: instances[%u]: unknown machine \"%s\" (built: %s)\n", b,
                    bi->machine, fs_catalog_names());
            return -1;
        }
        char err[256];
        void *params = fs_catalog_params(model, bi->overrides, err, sizeof err);
        if (!params) {
            fprintf(stderr, "fieldsimd: instances[%u] (%s): %s\n", b, bi->machine, err);
            return -1;
        }
        fs_instance_options opt;
        fs_instance_options_default(&opt);
        opt.require_lease = 1; /* boot instances too: commands only from a lease holder */
        opt.dt = bi->dt > 0 ? bi->dt : cfg->dt;
        opt.rtf = bi->rate >= 0 ? bi->rate : cfg->rate;
        opt.publish_hz = bi->publish_hz > 0 ? bi->publish_hz : cfg->publish_hz;
        char *ov = bi->overrides ? json_dumps(bi->overrides, JSON_COMPACT) : NULL;
        for (unsigned k = 0; k < bi->count; k++) {
            fs_instance_id id;
            int rc = fs_engine_create_instance(e, model, params, &opt, &id);
            if (rc != FS_OK) {
                fprintf(stderr, "fieldsimd: instances[%u] (%s): %s\n", b, bi->machine,
                        fs_engine_strerror(rc));
                free(params);
                free(ov);
                return -1;
            }
#ifdef FS_HAVE_DDS
            if (dds && ov)
                fs_dds_server_note_overrides(dds, id, ov);
#else
            (void)dds;
#endif
        }
        free(ov);
        free(params);
    }
    return 0;
}

/* What one fieldsimd process is made of. Each part may be absent: no
 * engine with --gateway-only; no DDS server with --no-dds (or in a build
 * without DDS); the gateway's DDS client only where the gateway reaches the
 * domain; no gateway unless configured. Built in this order, torn down in
 * reverse (fieldsimd_teardown), all on the main thread. */
typedef struct fieldsimd {
    fs_engine *engine;     /* the local simulations */
    fs_holdlog *holdlog;   /* one log line per hold of them */
    fs_recorder *recorder; /* MCAP recordings of them (server/record) */
    fs_live *live;         /* live exercises on them (server/training/live.h) */
#ifdef FS_HAVE_DDS
    fs_dds_server *dds_server; /* the engine on the DDS domain */
    fs_dds_client *dds_client; /* the gateway's own client of the domain */
#endif
#ifdef FS_HAVE_GATEWAY
    fs_gateway *gateway;
    fs_gateway *metrics; /* --metrics-port: /metrics, /healthz only */
#endif
#if defined(FS_HAVE_GATEWAY) && defined(FS_HAVE_DDS)
    fs_dds_client *metrics_dds; /* its DDS client when there is no engine */
#endif
} fieldsimd;

static int make_engine(fieldsimd *f, const fs_config *cfg, char *err, size_t errlen)
{
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = cfg->workers;
    ec.max_instances = cfg->max_instances;
    ec.rt_priority = cfg->rt_priority;
    ec.pin_workers = cfg->pin_workers;
    f->engine = fs_engine_create(&ec, err, errlen);
    if (!f->engine) {
        fprintf(stderr, "fieldsimd: engine: %s\n", err);
        return 2;
    }
    /* Every hold, whatever its route, logged once with its instance. */
    f->holdlog = fs_holdlog_start(f->engine, ec.max_instances);
    return 0;
}

/* Before the boot instances, so "record.all" records them too. */
static int make_recorder(fieldsimd *f, const fs_config *cfg, char *err, size_t errlen)
{
    if (!cfg->record_enabled)
        return 0;
    fs_recorder_config rc;
    fs_recorder_config_default(&rc);
    rc.dir = cfg->record_dir;
    rc.state_hz = cfg->record_state_hz;
    rc.record_all = cfg->record_all;
    rc.queue_bytes = cfg->record_queue_bytes;
    rc.compress = cfg->record_compress;
    f->recorder = fs_recorder_create(f->engine, &rc, err, errlen);
    if (!f->recorder)
        fprintf(stderr, "fieldsimd: %s\n", err);
    return f->recorder ? 0 : 1;
}

#ifdef FS_HAVE_DDS
static int make_dds_server(fieldsimd *f, const fs_config *cfg, char *err, size_t errlen)
{
    fs_dds_server_config dc = {
        cfg->dds_domain, cfg->server_id, cfg->accept_any_create, cfg->directory_period_s,
        cfg->dt,         cfg->rate,      cfg->publish_hz,        cfg->dds_rt_priority};
    f->dds_server = fs_dds_server_create(f->engine, &dc, err, errlen);
    if (!f->dds_server)
        fprintf(stderr, "fieldsimd: dds: %s\n", err);
    return f->dds_server ? 0 : 1;
}

/* The gateway's DDS client. Beside a DDS server it skips that server's
 * states: the gateway has them from the engine already. */
static int make_dds_client(fieldsimd *f, const fs_config *cfg, char *err, size_t errlen)
{
    char id[32];
    fs_dds_random_client_id("gateway", id, sizeof id); /* nobody can guess it */
    f->dds_client =
        f->dds_server ? fs_dds_client_create_skipping(cfg->dds_domain, id,
                                                      fs_dds_server_id(f->dds_server), err, errlen)
                      : fs_dds_client_create(cfg->dds_domain, id, true, err, errlen);
    if (!f->dds_client)
        fprintf(stderr, "fieldsimd: gateway dds: %s\n", err);
    return f->dds_client ? 0 : 1;
}
#endif

/* Build and start every part. Returns 0, or the exit status (parts built so
 * far are left for fieldsimd_teardown). */
static int fieldsimd_assemble(fieldsimd *f, const fs_config *cfg, const opts *o, json_t *gw_cfg)
{
    char err[512];
    int rc;
    if (!o->gateway_only && (rc = make_engine(f, cfg, err, sizeof err)) != 0)
        return rc;
    if (f->engine && (rc = make_recorder(f, cfg, err, sizeof err)) != 0)
        return rc;
    if (f->recorder) { /* exercises are recorded: none without a recorder */
        char dir[512];
        if (fs_paths_data("exercises", dir, sizeof dir) != 0)
            dir[0] = 0; /* exercise_start then takes inline exercises only */
        f->live = fs_live_create(f->engine, f->recorder, dir, err, sizeof err);
        if (!f->live) {
            fprintf(stderr, "fieldsimd: %s\n", err);
            return 1;
        }
    }
#ifdef FS_HAVE_DDS
    if (o->gateway_only && !cfg->dds_enabled) {
        fprintf(stderr, "fieldsimd: --gateway-only needs DDS (remove --no-dds)\n");
        return 2;
    }
    if (cfg->dds_enabled && f->engine && (rc = make_dds_server(f, cfg, err, sizeof err)) != 0)
        return rc;
    if (f->dds_server) /* OP_RECORD_START/STOP: the gateway's recorder */
        fs_dds_server_set_recorder(f->dds_server, f->recorder);
    fs_dds_server *dds_server = f->dds_server;
#else
    fs_dds_server *dds_server = NULL;
#endif
    if (f->engine && !o->no_boot && boot_instances(cfg, f->engine, dds_server, !o->config))
        return 2;
    int started = f->engine ? fs_engine_start(f->engine) : FS_OK;
    if (started != FS_OK) {
        fprintf(stderr, "fieldsimd: cannot start the engine's worker threads: %s\n",
                started == FS_EPERM ? "real-time priority not permitted (needs CAP_SYS_NICE)"
                                    : fs_engine_strerror(started));
        return 1;
    }
#ifdef FS_HAVE_DDS
    if (f->dds_server && fs_dds_server_start(f->dds_server, err, sizeof err)) {
        fprintf(stderr, "fieldsimd: dds: %s\n", err);
        return 1;
    }
#endif
#ifdef FS_HAVE_GATEWAY
    if (gw_cfg) {
        /* The gateway is a DDS participant either way: inside a server it
         * drives the local engine directly and every other server of the
         * domain through its own DDS client; the multi backend lists this
         * process's own instances once, under their local ids. */
#ifdef FS_HAVE_DDS
        if ((f->dds_server || o->gateway_only) && (rc = make_dds_client(f, cfg, err, sizeof err)))
            return rc;
        fs_dds_client *gw_dds = f->dds_client;
#else
        struct fs_dds_client *gw_dds = NULL;
#endif
        f->gateway = fs_gateway_create(f->engine, gw_dds, gw_cfg, err, sizeof err);
        if (f->gateway)
            fs_gateway_set_recorder(f->gateway, f->recorder);
        if (f->gateway)
            fs_gateway_set_exercises(f->gateway, f->live);
        if (!f->gateway || fs_gateway_start(f->gateway, err, sizeof err)) {
            fprintf(stderr, "fieldsimd: gateway: %s\n", err);
            return 1;
        }
    }
    /* --metrics-port: /metrics and /healthz alone, plain HTTP, beside the
     * gateway or without one (a container's health probe needs no token and
     * no TLS); over the engine, or with its own DDS client when there is
     * none (gateway-only). */
    if (o->metrics_port >= 0) {
        fs_dds_client *mdds = NULL;
#ifdef FS_HAVE_DDS
        if (!f->engine) {
            char id[32];
            snprintf(id, sizeof id, "metrics-%ld", (long)getpid());
            f->metrics_dds = fs_dds_client_create(cfg->dds_domain, id, true, err, sizeof err);
            if (!f->metrics_dds) {
                fprintf(stderr, "fieldsimd: metrics dds: %s\n", err);
                return 1;
            }
            mdds = f->metrics_dds;
        }
#endif
        json_t *mc = json_pack("{s:I, s:s, s:b}", "port", (json_int_t)o->metrics_port, "bind",
                               o->metrics_bind ? o->metrics_bind : "127.0.0.1", "metrics_only", 1);
        f->metrics = fs_gateway_create(f->engine, mdds, mc, err, sizeof err);
        json_decref(mc);
        if (!f->metrics || fs_gateway_start(f->metrics, err, sizeof err)) {
            fprintf(stderr, "fieldsimd: metrics: %s\n", err);
            return 1;
        }
    }
#else
    (void)gw_cfg;
#endif
    return 0;
}

/* What this process serves, in one line. */
static void fieldsimd_describe(const fieldsimd *f, const fs_config *cfg, const opts *o)
{
    char what[256] = "";
    if (f->engine)
        snprintf(what, sizeof what, "%zu instance(s) on %u worker(s) [machines: %s]",
                 fs_engine_list(f->engine, NULL, 0), fs_engine_n_workers(f->engine),
                 fs_catalog_names());
    else
        snprintf(what, sizeof what, "no local engine (gateway only)");
    fprintf(stderr, "fieldsimd: %s config; serving %s", o->config ? o->config : "embedded", what);
#ifdef FS_HAVE_DDS
    if (f->dds_server)
        fprintf(stderr, "; DDS domain %d as server %u", cfg->dds_domain,
                fs_dds_server_id(f->dds_server));
    else if (f->dds_client)
        fprintf(stderr, "; DDS domain %d as client %s", cfg->dds_domain,
                fs_dds_client_id(f->dds_client));
#else
    (void)cfg;
#endif
#ifdef FS_HAVE_GATEWAY
    if (f->gateway)
        fprintf(stderr, "; gateway http://127.0.0.1:%d/", fs_gateway_port(f->gateway));
    if (f->metrics)
        fprintf(stderr, "; metrics http://%s:%d/metrics",
                o->metrics_bind ? o->metrics_bind : "127.0.0.1", fs_gateway_port(f->metrics));
#endif
    fprintf(stderr, "\nfieldsimd: stop with Ctrl-C (SIGINT) or SIGTERM\n");
}

static void fieldsimd_teardown(fieldsimd *f)
{
#ifdef FS_HAVE_GATEWAY
    fs_gateway_destroy(f->metrics);
    fs_gateway_destroy(f->gateway);
#ifdef FS_HAVE_DDS
    if (f->metrics_dds)
        fs_dds_client_destroy(f->metrics_dds);
#endif
#endif
#ifdef FS_HAVE_DDS
    if (f->dds_client)
        fs_dds_client_destroy(f->dds_client);
    if (f->dds_server)
        fs_dds_server_destroy(f->dds_server);
#endif
    fs_live_destroy(f->live);         /* ends every running exercise, recorded */
    fs_recorder_destroy(f->recorder); /* completes every open recording */
    if (f->engine) {
        fs_engine_stop(f->engine);
        fs_holdlog_stop(f->holdlog);
        fs_engine_destroy(f->engine);
    }
}

/* The config as loaded and overridden by the flags; the gateway section to
 * start (or NULL) in *gw_cfg. Returns 0, or -1 (reason printed). */
static int load_config(const opts *o, fs_config *cfg, json_t **gw_cfg)
{
    char err[512];
    int rc = o->config ? fs_config_load(cfg, o->config, err, sizeof err)
                       : fs_config_parse(cfg, fs_config_default_json, "embedded fieldsimd.json",
                                         err, sizeof err);
    if (rc) {
        fprintf(stderr, "fieldsimd: bad configuration: %s\n", err);
        return -1;
    }
    *gw_cfg = fieldsimd_opts_apply(o, cfg);
    return 0;
}

/* SIGHUP: the config file again, and the gateway's new section handed over. */
static void reload(const fieldsimd *f, const opts *o)
{
#ifdef FS_HAVE_GATEWAY
    if (!f->gateway) {
        fprintf(stderr, "fieldsimd: SIGHUP: no gateway here, nothing to reload\n");
        return;
    }
    fs_config cfg;
    json_t *gw_cfg = NULL;
    if (load_config(o, &cfg, &gw_cfg) != 0) {
        fprintf(stderr, "fieldsimd: SIGHUP: kept the running configuration\n");
        return;
    }
    char err[512];
    if (!gw_cfg)
        fprintf(stderr, "fieldsimd: SIGHUP: the gateway section is gone; a restart stops it\n");
    else if (fs_gateway_reload(f->gateway, gw_cfg, err, sizeof err) != 0)
        fprintf(stderr, "fieldsimd: SIGHUP: gateway: %s\n", err);
    json_decref(gw_cfg);
    fs_config_free(&cfg);
#else
    (void)f;
    (void)o;
#endif
}

int main(int argc, char **argv)
{
    opts o;
    if (fieldsimd_opts_parse(argc, argv, &o))
        return 2;
    fs_config cfg;
    json_t *gw_cfg = NULL;
    if (load_config(&o, &cfg, &gw_cfg) != 0)
        return 2;
    if (o.print_config) {
        json_t *eff = fieldsimd_opts_effective(&o, &cfg, gw_cfg);
        char *text = json_dumps(eff, JSON_INDENT(2) | JSON_PRESERVE_ORDER);
        if (text)
            puts(text);
        free(text);
        json_decref(eff);
        json_decref(gw_cfg);
        fs_config_free(&cfg);
        return 0;
    }
    fieldsimd_log_level_cyclone(o.log_level);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    /* Block the stop signals in every thread (workers, DDS, gateway inherit
     * this mask); main takes them with sigtimedwait, so none is missed. */
    sigset_t stop_set, old_set;
    sigemptyset(&stop_set);
    sigaddset(&stop_set, SIGINT);
    sigaddset(&stop_set, SIGTERM);
    sigaddset(&stop_set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &stop_set, &old_set);

    fieldsimd f = {0};
    int status = fieldsimd_assemble(&f, &cfg, &o, gw_cfg);
    if (status == 0) {
#ifdef FS_HAVE_GATEWAY
        if (f.gateway)
            fieldsimd_log_level_lws(o.log_level);
#endif
        if (o.log_level >= FIELDSIMD_LOG_INFO)
            fieldsimd_describe(&f, &cfg, &o);
        while (!g_stop) {
            /* Wait for a stop signal (blocked in every thread, taken here)
             * or the next heap trim, whichever comes first. */
            const struct timespec period = {HEAP_TRIM_PERIOD_S, 0};
            int sig = sigtimedwait(&stop_set, NULL, &period);
            if (sig > 0)
                on_signal(sig);
            else if (errno == EAGAIN)
                trim_heap(o.log_level);
            if (g_reload) {
                g_reload = 0;
                reload(&f, &o);
            }
        }
        fprintf(stderr, "fieldsimd: shutting down\n");
    }
    fieldsimd_teardown(&f);
    if (gw_cfg)
        json_decref(gw_cfg);
    fs_config_free(&cfg);
    if (status == 0)
        fprintf(stderr, "fieldsimd: stopped\n");
    return status;
}
