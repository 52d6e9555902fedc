/* fieldsimd_opts.c — fieldsimd's command line (fieldsimd_opts.h). */
#include "fieldsimd_opts.h"

#include <dds/dds.h>
#include <errno.h>
#include <getopt.h>
#include <libwebsockets.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds_qos.h"
#include "fs_version.h"

static void usage(FILE *f)
{
    fprintf(
        f, "usage: fieldsimd [options]\n"
           "  -c, --config FILE     configuration (default: the embedded config/fieldsimd.json)\n"
           "      --print-config    print the effective configuration (after --config and the\n"
           "                        flags below; token values masked) and exit\n"
           "      --domain N        DDS domain id (overrides dds.domain)\n"
           "      --server-id N     server id on the domain (overrides server.id)\n"
           "      --workers N       worker threads, 0 = one per core (overrides server.workers)\n"
           "      --rt-priority N   workers SCHED_FIFO at N (1..99; overrides server.rt_priority)\n"
           "      --io-rt-priority N  the gateway's service thread and the DDS publisher\n"
           "                        thread SCHED_FIFO at N (1..99; best above --rt-priority;\n"
           "                        overrides gateway.rt_priority and dds.rt_priority)\n"
           "      --pin-workers     worker i on the i-th CPU of the process (server.pin_workers)\n"
           "      --no-boot         do not create the configured instances\n"
           "      --no-dds          do not join a DDS domain\n"
           "      --no-gateway      do not start the WebSocket gateway\n"
           "      --gateway-only    no local engine: the gateway drives the DDS domain's servers\n"
           "  -p, --port N          gateway port (overrides gateway.port; 0 = any free port)\n"
           "      --bind ADDR       gateway listen address (overrides gateway.bind)\n"
           "      --metrics-port N  serve /metrics and /healthz on a port of their own (for a\n"
           "                        host without a gateway; 0 = any free port)\n"
           "      --metrics-bind ADDR  its listen address [127.0.0.1]\n"
           "      --trace-hops FILE per-hop timestamps of operators' commands to FILE (CSV;\n"
           "                        overrides gateway.trace_hops; off by default)\n"
           "      --log-level L     error, warn, info (default) or debug: fieldsimd's own\n"
           "                        messages, the libwebsockets log mask and Cyclone DDS's\n"
           "                        log categories (debug: also its tracing, to stderr)\n"
           "  -h, --help            this text, on stdout\n"
           "  -V, --version         the version\n"
           "Signals: SIGINT/SIGTERM stop; SIGHUP reloads the gateway's tokens and TLS\n"
           "certificate without dropping sessions.\n"
           "Environment: CYCLONEDDS_URI (default: cyclonedds.xml from the config dir, else\n"
           "the shipped one). Exit status: 0 stopped by a signal, 1 a part failed to start,\n"
           "2 a bad option or configuration.\n");
}

static int parse_long(const char *flag, const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = s ? strtol(s, &end, 10) : 0;
    if (!s || !*s || errno || *end || v < lo || v > hi) {
        fprintf(stderr, "fieldsimd: --%s expects an integer in [%ld, %ld]\n", flag, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

enum {
    OPT_PRINT_CONFIG = 256,
    OPT_DOMAIN,
    OPT_SERVER_ID,
    OPT_WORKERS,
    OPT_RT_PRIORITY,
    OPT_IO_RT_PRIORITY,
    OPT_PIN_WORKERS,
    OPT_NO_BOOT,
    OPT_NO_DDS,
    OPT_NO_GATEWAY,
    OPT_GATEWAY_ONLY,
    OPT_BIND,
    OPT_METRICS_PORT,
    OPT_METRICS_BIND,
    OPT_LOG_LEVEL,
    OPT_TRACE_HOPS,
};

int fieldsimd_opts_parse(int argc, char **argv, fieldsimd_opts *o)
{
    static const struct option longs[] = {
        {"config", required_argument, NULL, 'c'},
        {"print-config", no_argument, NULL, OPT_PRINT_CONFIG},
        {"domain", required_argument, NULL, OPT_DOMAIN},
        {"server-id", required_argument, NULL, OPT_SERVER_ID},
        {"workers", required_argument, NULL, OPT_WORKERS},
        {"rt-priority", required_argument, NULL, OPT_RT_PRIORITY},
        {"io-rt-priority", required_argument, NULL, OPT_IO_RT_PRIORITY},
        {"pin-workers", no_argument, NULL, OPT_PIN_WORKERS},
        {"no-boot", no_argument, NULL, OPT_NO_BOOT},
        {"no-dds", no_argument, NULL, OPT_NO_DDS},
        {"no-gateway", no_argument, NULL, OPT_NO_GATEWAY},
        {"gateway-only", no_argument, NULL, OPT_GATEWAY_ONLY},
        {"port", required_argument, NULL, 'p'},
        {"bind", required_argument, NULL, OPT_BIND},
        {"metrics-port", required_argument, NULL, OPT_METRICS_PORT},
        {"metrics-bind", required_argument, NULL, OPT_METRICS_BIND},
        {"log-level", required_argument, NULL, OPT_LOG_LEVEL},
        {"trace-hops", required_argument, NULL, OPT_TRACE_HOPS},
        {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},
        {NULL, 0, NULL, 0},
    };
    memset(o, 0, sizeof *o);
    o->domain = o->server_id = o->workers = o->port = o->rt_priority = o->metrics_port =
        o->io_rt_priority = -1;
    o->log_level = FIELDSIMD_LOG_INFO;
    opterr = 0;
    optind = 1;
    int c, idx;
    while ((c = getopt_long(argc, argv, ":c:p:hV", longs, &idx)) != -1) {
        int bad = 0;
        switch (c) {
        case 'h':
            usage(stdout);
            exit(0);
        case 'V':
            FS_PRINT_VERSION("fieldsimd");
            exit(0);
        case 'c':
            o->config = optarg;
            break;
        case OPT_PRINT_CONFIG:
            o->print_config = 1;
            break;
        case OPT_DOMAIN:
            bad = parse_long("domain", optarg, 0, 230, &o->domain);
            break;
        case OPT_SERVER_ID:
            bad = parse_long("server-id", optarg, 1, 4294967295L, &o->server_id);
            break;
        case OPT_WORKERS:
            bad = parse_long("workers", optarg, 0, 256, &o->workers);
            break;
        case OPT_RT_PRIORITY:
            bad = parse_long("rt-priority", optarg, 0, 99, &o->rt_priority);
            break;
        case OPT_IO_RT_PRIORITY:
            bad = parse_long("io-rt-priority", optarg, 0, 99, &o->io_rt_priority);
            break;
        case OPT_PIN_WORKERS:
            o->pin_workers = 1;
            break;
        case OPT_TRACE_HOPS:
            o->trace_hops = optarg;
            break;
        case OPT_NO_BOOT:
            o->no_boot = 1;
            break;
        case OPT_NO_DDS:
            o->no_dds = 1;
            break;
        case OPT_NO_GATEWAY:
            o->no_gateway = 1;
            break;
        case OPT_GATEWAY_ONLY:
            o->gateway_only = 1;
            break;
        case 'p':
            bad = parse_long("port", optarg, 0, 65535, &o->port);
            break;
        case OPT_BIND:
            o->bind = optarg;
            break;
        case OPT_METRICS_PORT:
            bad = parse_long("metrics-port", optarg, 0, 65535, &o->metrics_port);
            break;
        case OPT_METRICS_BIND:
            o->metrics_bind = optarg;
            break;
        case OPT_LOG_LEVEL: {
            static const char *const names[] = {"error", "warn", "info", "debug"};
            bad = 1;
            for (int i = 0; i < 4; i++)
                if (strcmp(optarg, names[i]) == 0) {
                    o->log_level = (fieldsimd_log_level)i;
                    bad = 0;
                }
            if (bad)
                fprintf(stderr, "fieldsimd: --log-level expects error, warn, info or debug\n");
            break;
        }
        case ':':
            fprintf(stderr, "fieldsimd: %s needs a value (try --help)\n", argv[optind - 1]);
            return 2;
        default:
            fprintf(stderr, "fieldsimd: unknown option \"%s\" (try --help)\n", argv[optind - 1]);
            return 2;
        }
        if (bad)
            return 2;
    }
    if (optind < argc) {
        fprintf(stderr, "fieldsimd: unexpected argument \"%s\" (try --help)\n", argv[optind]);
        return 2;
    }
    if (o->gateway_only && o->no_gateway) {
        fprintf(stderr, "fieldsimd: --gateway-only and --no-gateway contradict each other\n");
        return 2;
    }
    return 0;
}

json_t *fieldsimd_opts_apply(const fieldsimd_opts *o, fs_config *cfg)
{
    if (o->domain >= 0)
        cfg->dds_domain = (int)o->domain;
    if (o->server_id > 0)
        cfg->server_id = (uint32_t)o->server_id;
    if (o->workers >= 0)
        cfg->workers = (unsigned)o->workers;
    if (o->rt_priority >= 0)
        cfg->rt_priority = (int)o->rt_priority;
    if (o->io_rt_priority >= 0)
        cfg->dds_rt_priority = (int)o->io_rt_priority;
    if (o->pin_workers)
        cfg->pin_workers = true;
    if (o->no_dds)
        cfg->dds_enabled = false;
    /* a gateway runs when configured, or asked for on the command line */
    if (o->no_gateway || !(cfg->gateway || o->gateway_only || o->port >= 0 || o->bind))
        return NULL;
    json_t *gw = cfg->gateway ? json_deep_copy(cfg->gateway) : json_object();
    if (o->port >= 0)
        json_object_set_new(gw, "port", json_integer(o->port));
    if (o->bind)
        json_object_set_new(gw, "bind", json_string(o->bind));
    if (o->trace_hops)
        json_object_set_new(gw, "trace_hops", json_string(o->trace_hops));
    if (o->io_rt_priority >= 0)
        json_object_set_new(gw, "rt_priority", json_integer(o->io_rt_priority));
    return gw;
}

/* Token values are secrets; everything else in the config is not (paths to
 * keys are paths, not keys). */
static void mask_secrets(json_t *gw)
{
    json_t *tokens = json_object_get(gw, "tokens");
    size_t i;
    json_t *t;
    json_array_foreach(tokens, i, t)
    {
        if (json_is_object(t) && json_object_get(t, "token"))
            json_object_set_new(t, "token", json_string("***"));
    }
}

static void set_in(json_t *root, const char *section, const char *key, json_t *v)
{
    json_t *s = json_object_get(root, section);
    if (!json_is_object(s)) {
        s = json_object();
        json_object_set_new(root, section, s);
    }
    json_object_set_new(s, key, v);
}

json_t *fieldsimd_opts_effective(const fieldsimd_opts *o, const fs_config *cfg,
                                 const json_t *gw_cfg)
{
    json_t *root = json_deep_copy(cfg->root);
    set_in(root, "server", "id", json_integer(cfg->server_id));
    set_in(root, "server", "workers", json_integer(cfg->workers));
    set_in(root, "server", "rt_priority", json_integer(cfg->rt_priority));
    set_in(root, "server", "pin_workers", json_boolean(cfg->pin_workers));
    set_in(root, "dds", "enabled", json_boolean(cfg->dds_enabled && !o->gateway_only ? 1 : 0));
    set_in(root, "dds", "domain", json_integer(cfg->dds_domain));
    set_in(root, "dds", "rt_priority", json_integer(cfg->dds_rt_priority));
    if (o->gateway_only || o->no_boot)
        json_object_set_new(root, "instances", json_array());
    if (o->gateway_only)
        json_object_set_new(root, "gateway_only", json_true());
    if (gw_cfg) {
        json_t *gw = json_deep_copy(gw_cfg);
        mask_secrets(gw);
        json_object_set_new(root, "gateway", gw);
    } else {
        json_object_del(root, "gateway");
    }
    if (o->metrics_port >= 0) {
        set_in(root, "metrics", "port", json_integer(o->metrics_port));
        set_in(root, "metrics", "bind",
               json_string(o->metrics_bind ? o->metrics_bind : "127.0.0.1"));
    }
    return root;
}

void fieldsimd_log_level_lws(fieldsimd_log_level level)
{
    static const int masks[] = {
        LLL_ERR | LLL_USER,
        LLL_ERR | LLL_WARN | LLL_USER,
        LLL_ERR | LLL_WARN | LLL_USER,
        LLL_ERR | LLL_WARN | LLL_NOTICE | LLL_INFO | LLL_DEBUG | LLL_USER,
    };
    lws_set_log_level(masks[level], NULL);
}

uint32_t fieldsimd_cyclone_log_mask(fieldsimd_log_level level)
{
    /* Cyclone's log categories (dds/ddsrt/log.h), cumulative like Cyclone's
     * own Tracing/Verbosity names (severe, warning, info, config, fine):
     * error keeps fatal and error, warn adds warnings (Cyclone's default),
     * info adds its informational messages (interface selection, a thread
     * alive again), debug adds the trace categories of verbosity "fine". */
    static const uint32_t masks[] = {
        DDS_LC_FATAL | DDS_LC_ERROR,
        DDS_LC_FATAL | DDS_LC_ERROR | DDS_LC_WARNING,
        DDS_LC_FATAL | DDS_LC_ERROR | DDS_LC_WARNING | DDS_LC_INFO,
        DDS_LC_FATAL | DDS_LC_ERROR | DDS_LC_WARNING | DDS_LC_INFO | DDS_LC_CONFIG |
            DDS_LC_DISCOVERY | DDS_LC_THROTTLE,
    };
    return masks[level];
}

void fieldsimd_log_level_cyclone(fieldsimd_log_level level)
{
    /* The log sink (stderr) filters on this mask, for the global log and
     * every domain's alike (Cyclone's dds_log_cfg tests it before writing). */
    dds_set_log_mask(fieldsimd_cyclone_log_mask(level) &
                     (DDS_LC_FATAL | DDS_LC_ERROR | DDS_LC_WARNING | DDS_LC_INFO));
    if (level != FIELDSIMD_LOG_DEBUG)
        return;
    /* The trace categories are a domain's Tracing configuration: append it
     * to CYCLONEDDS_URI (after the config file, so it wins), before the first
     * participant. Verbosity "fine" = config, discovery, throttle. */
    fs_dds_default_uri();
    const char *uri = getenv("CYCLONEDDS_URI");
    char buf[8192];
    snprintf(buf, sizeof buf,
             "%s%s<Tracing><Verbosity>fine</Verbosity><OutputFile>stderr</OutputFile></Tracing>",
             uri ? uri : "", uri && *uri ? "," : "");
    setenv("CYCLONEDDS_URI", buf, 1);
}
