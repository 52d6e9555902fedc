/* ctl_gateway.c — the fieldsim-ctl commands that go through a gateway
 * (fieldsim.v1 over WebSocket, clients/wsc/gwc.h) because DDS has no
 * request for them yet: recording and replay (docs/recording.md).
 *
 *   fieldsim-ctl record start INSTANCE [--name F.mcap] [--state-hz HZ] [GW]
 *   fieldsim-ctl record stop INSTANCE [GW]
 *   fieldsim-ctl replay NAME.mcap [--rtf R] [--source ID] [GW]
 *   fieldsim-ctl replay-seek INSTANCE STEP [GW]
 *   GW: [--gateway HOST:PORT] [--token T]
 *
 * The gateway defaults to 127.0.0.1:8080; the token to $FIELDSIM_TOKEN (these
 * ops need the admin role; local mode on loopback needs none). Prints the
 * reply as one JSON line. Exit status as fieldsim-ctl's. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl_gateway.h"
#include "gwc.h"

static int usage(void)
{
    fprintf(stderr,
            "usage: fieldsim-ctl COMMAND ... [--gateway HOST:PORT] [--token T]\n"
            "  record start INSTANCE [--name F.mcap] [--state-hz HZ] | record stop INSTANCE\n"
            "  replay NAME.mcap [--rtf R] [--source ID] | replay-seek INSTANCE STEP\n");
    return 2;
}

static int number(const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    return end != s && *end == 0 ? 0 : -1;
}

int ctl_gateway(int argc, char **argv, double timeout)
{
    const char *cmd = argv[0];
    const char *gateway = "127.0.0.1:8080", *token = getenv("FIELDSIM_TOKEN");
    const char *name = NULL;
    double state_hz = -1, rtf = 1, source = 0;
    enum { O_GATEWAY = 256, O_TOKEN, O_NAME, O_STATE_HZ, O_RTF, O_SOURCE };
    static const struct option opts[] = {{"gateway", required_argument, NULL, O_GATEWAY},
                                         {"token", required_argument, NULL, O_TOKEN},
                                         {"name", required_argument, NULL, O_NAME},
                                         {"state-hz", required_argument, NULL, O_STATE_HZ},
                                         {"rtf", required_argument, NULL, O_RTF},
                                         {"source", required_argument, NULL, O_SOURCE},
                                         {NULL, 0, NULL, 0}};
    int o;
    optind = 0; /* glibc: a fresh scan (main's getopt_long ran before) */
    while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        if (o == O_GATEWAY)
            gateway = optarg;
        else if (o == O_TOKEN)
            token = optarg;
        else if (o == O_NAME)
            name = optarg;
        else if ((o == O_STATE_HZ && number(optarg, &state_hz) == 0) ||
                 (o == O_RTF && number(optarg, &rtf) == 0) ||
                 (o == O_SOURCE && number(optarg, &source) == 0))
            ;
        else
            return usage();
    }
    /* The operands, left at the end by getopt_long. */
    const char *pos[3] = {NULL, NULL, NULL};
    int n_pos = argc - optind;
    if (n_pos > 3)
        return usage();
    for (int k = 0; k < n_pos; k++)
        pos[k] = argv[optind + k];
    json_t *req = NULL;
    if (!strcmp(cmd, "record") && n_pos == 2 &&
        (!strcmp(pos[0], "start") || !strcmp(pos[0], "stop"))) {
        req = json_pack("{s:s,s:s,s:s}", "op", "record", "action", pos[0], "instance", pos[1]);
        if (name)
            json_object_set_new(req, "name", json_string(name));
        if (state_hz >= 0)
            json_object_set_new(req, "state_hz", json_real(state_hz));
    } else if (!strcmp(cmd, "replay") && n_pos == 1) {
        req = json_pack("{s:s,s:s,s:f,s:f}", "op", "replay", "name", pos[0], "rtf", rtf, "source",
                        source);
    } else if (!strcmp(cmd, "replay-seek") && n_pos == 2) {
        double step;
        if (number(pos[1], &step) != 0)
            return usage();
        req = json_pack("{s:s,s:s,s:f}", "op", "replay_seek", "instance", pos[0], "step", step);
    } else {
        return usage();
    }
    char host[256];
    const char *colon = strrchr(gateway, ':');
    int port = colon ? atoi(colon + 1) : 0;
    if (!colon || port <= 0 || port > 65535 || (size_t)(colon - gateway) >= sizeof host) {
        json_decref(req);
        fprintf(stderr, "fieldsim-ctl: --gateway wants HOST:PORT\n");
        return 2;
    }
    memcpy(host, gateway, (size_t)(colon - gateway));
    host[colon - gateway] = 0;
    char err[256];
    fs_gwc *g = fs_gwc_open(host, port, token, NULL, timeout, err, sizeof err);
    if (!g) {
        json_decref(req);
        fprintf(stderr, "fieldsim-ctl: gateway %s: %s\n", gateway, err);
        return 3;
    }
    json_t *reply = fs_gwc_call(g, req, timeout, err, sizeof err);
    fs_gwc_close(g);
    if (!reply) {
        fprintf(stderr, "fieldsim-ctl: %s: %s\n", cmd, err);
        return err[0] ? 1 : 3;
    }
    char *text = json_dumps(reply, JSON_COMPACT | JSON_SORT_KEYS);
    printf("%s\n", text ? text : "{}");
    free(text);
    json_decref(reply);
    return 0;
}
