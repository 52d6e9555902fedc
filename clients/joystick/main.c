/* main.c — fieldsim-joy: the native gamepad operator station.
 *
 *   fieldsim-joy [--machine forwarder|shovel] [--mapping FILE]
 *                [--instance ID] [--no-create] [--force]
 *                [--url ws://HOST:PORT | --host H --port P] [--token T]
 *                [--dds [--domain N]] [--virtual] [--duration S] [--quiet]
 *
 * Attaches to an instance (or creates one of --machine), takes its control
 * lease, and drives it from the first game controller, with the machine's
 * mapping file (default config/joystick-<machine>.json beside the program,
 * see server/paths/fs_paths.h). A one-line status
 * (state, latency, lease, the mapped axes) is redrawn in place on stderr.
 * Pad unplugged or server lost: commands go to neutral, it reconnects. Stop
 * with Ctrl-C (it sends neutral and releases the lease).
 * Exit status: 0 after a clean stop, 2 on a usage or mapping error.
 */
#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fs_cli.h"
#include "catalog.h"
#include "fs_paths.h"
#include "joy_station.h"

static volatile sig_atomic_t g_stop;
static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_until(double t)
{
    double d = t - now_s();
    if (d <= 0)
        return;
    struct timespec ts = {(time_t)d, (long)((d - (double)(time_t)d) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR && !g_stop)
        ;
}

static void usage(FILE *out)
{
    fprintf(out, "usage: fieldsim-joy [--machine forwarder|shovel] [--mapping FILE]\n"
                 "         [--instance ID] [--no-create] [--force]\n"
                 "         [--url ws://HOST:PORT | --host H --port P] [--token T]\n"
                 "         [--dds [--domain N]] [--virtual] [--duration S] [--quiet]\n");
}

static int parse_url(const char *url, char *host, size_t cap, int *port)
{
    if (strncmp(url, "ws://", 5) != 0)
        return -1;
    const char *h = url + 5, *colon = strrchr(h, ':');
    if (!colon || (size_t)(colon - h) >= cap)
        return -1;
    memcpy(host, h, (size_t)(colon - h));
    host[colon - h] = 0;
    *port = atoi(colon + 1);
    return *port > 0 ? 0 : -1;
}

int main(int argc, char **argv)
{
    fs_cli_standard(argc, argv, "fieldsim-joy", usage);
    const char *machine = "forwarder", *mapping = NULL, *instance = "", *token = NULL;
    char host[128] = "127.0.0.1";
    int port = 8080, use_dds = 0, domain = 0, may_create = 1, force = 0, virt = 0, quiet = 0;
    double duration = 0;
    /* getopt_long: "--opt=value" and "--opt value" both work. */
    enum {
        O_MACHINE = 256,
        O_MAPPING,
        O_INSTANCE,
        O_NO_CREATE,
        O_FORCE,
        O_URL,
        O_HOST,
        O_PORT,
        O_TOKEN,
        O_DDS,
        O_DOMAIN,
        O_VIRTUAL,
        O_DURATION,
        O_QUIET
    };
    static const struct option opts[] = {{"machine", required_argument, NULL, O_MACHINE},
                                         {"mapping", required_argument, NULL, O_MAPPING},
                                         {"instance", required_argument, NULL, O_INSTANCE},
                                         {"no-create", no_argument, NULL, O_NO_CREATE},
                                         {"force", no_argument, NULL, O_FORCE},
                                         {"url", required_argument, NULL, O_URL},
                                         {"host", required_argument, NULL, O_HOST},
                                         {"port", required_argument, NULL, O_PORT},
                                         {"token", required_argument, NULL, O_TOKEN},
                                         {"dds", no_argument, NULL, O_DDS},
                                         {"domain", required_argument, NULL, O_DOMAIN},
                                         {"virtual", no_argument, NULL, O_VIRTUAL},
                                         {"duration", required_argument, NULL, O_DURATION},
                                         {"quiet", no_argument, NULL, O_QUIET},
                                         {NULL, 0, NULL, 0}};
    int o;
    while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (o) {
        case O_MACHINE:
            machine = optarg;
            break;
        case O_MAPPING:
            mapping = optarg;
            break;
        case O_INSTANCE:
            instance = optarg;
            break;
        case O_NO_CREATE:
            may_create = 0;
            break;
        case O_FORCE:
            force = 1;
            break;
        case O_URL:
            if (parse_url(optarg, host, sizeof host, &port) != 0) {
                fprintf(stderr, "fieldsim-joy: --url must look like ws://127.0.0.1:8080\n");
                return 2;
            }
            break;
        case O_HOST:
            snprintf(host, sizeof host, "%s", optarg);
            break;
        case O_PORT:
            port = atoi(optarg);
            break;
        case O_TOKEN:
            token = optarg;
            break;
        case O_DDS:
            use_dds = 1;
            break;
        case O_DOMAIN:
            domain = atoi(optarg);
            break;
        case O_VIRTUAL:
            virt = 1;
            break;
        case O_DURATION:
            duration = atof(optarg);
            break;
        case O_QUIET:
            quiet = 1;
            break;
        default:
            usage(stderr);
            return 2;
        }
    }
    if (optind < argc) {
        usage(stderr);
        return 2;
    }
    char path[512], err[256];
    if (!mapping) {
        /* Beside the program, not in the current directory (fs_paths.h):
         * the same file the gateway serves to the browser station. */
        char rel[96];
        snprintf(rel, sizeof rel, "config/joystick-%.40s.json", machine);
        if (fs_paths_data(rel, path, sizeof path) != 0) {
            fprintf(stderr,
                    "fieldsim-joy: no mapping file %s in the data dir (give --mapping FILE)\n",
                    rel);
            return 2;
        }
        mapping = path;
    }
    joy_config cfg;
    if (joy_config_load(mapping, &cfg, err, sizeof err) != 0) {
        fprintf(stderr, "fieldsim-joy: %s\n", err);
        return 2;
    }
    /* DDS lays commands out by this build's field table, so the mapping must
     * fit it now; over WebSocket it is checked at each attach against the
     * fields the server announces (joy_transport_ws_check). */
    const fs_model *mdl = use_dds ? fs_catalog_find(cfg.map.machine) : NULL;
    if (use_dds && !mdl) {
        fprintf(stderr, "fieldsim-joy: %s: no machine \"%s\"\n", mapping, cfg.map.machine);
        return 2;
    }
    if (mdl && joy_mapping_check(&cfg.map, mdl->command_fields, mdl->n_command_fields, err,
                                 sizeof err) != 0) {
        fprintf(stderr, "fieldsim-joy: %s: %s\n", mapping, err);
        return 2;
    }
    joy_pad *pad = joy_pad_init(err, sizeof err);
    if (!pad) {
        fprintf(stderr, "fieldsim-joy: %s\n", err);
        return 2;
    }
    if (virt && joy_pad_attach_virtual() < 0)
        fprintf(stderr, "fieldsim-joy: could not attach a virtual pad\n");
    joy_transport tr = {0};
    int trc = use_dds ? joy_transport_dds(&tr, domain, err, sizeof err)
                      : joy_transport_ws(&tr, host, port, token);
    if (trc != 0) {
        fprintf(stderr, "fieldsim-joy: %s\n", use_dds ? err : "out of memory");
        joy_pad_quit(pad);
        return 2;
    }
    joy_transport_ws_check(&tr, &cfg.map);
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);
    joy_station s;
    joy_station_init(&s, &cfg, pad, &tr, instance, may_create, force);
    const double dt = 1.0 / cfg.rate_hz;
    double t0 = now_s(), next = t0, next_status = t0;
    char line[512];
    while (!g_stop && (duration <= 0 || now_s() - t0 < duration)) {
        next += dt;
        joy_station_tick(&s, now_s(), next - now_s());
        if (!quiet && now_s() >= next_status) {
            joy_status_line(&s, line, sizeof line);
            fprintf(stderr, "\r\033[K%s", line);
            next_status = now_s() + 0.2;
        }
        sleep_until(next);
        if (now_s() - next > 1.0)
            next = now_s(); /* after a stall (reconnect), do not race to catch up */
    }
    joy_station_stop(&s);
    if (!quiet) {
        joy_status_line(&s, line, sizeof line);
        fprintf(stderr, "\r\033[K%s\nfieldsim-joy: sent %llu commands, %u attaches\n", line,
                (unsigned long long)s.st.sent, s.st.attaches);
    }
    joy_transport_destroy(&tr);
    joy_pad_quit(pad);
    return 0;
}
