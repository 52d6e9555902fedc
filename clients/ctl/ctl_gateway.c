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

int ctl_gateway(const char *cmd, int argc, char **argv, double timeout)
{
    const char *gateway = "127.0.0.1:8080", *token = getenv("FIELDSIM_TOKEN");
    const char *name = NULL;
    double state_hz = -1, rtf = 1, source = 0;
    const char *pos[3] = {NULL, NULL, NULL};
    int n_pos = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--gateway") && v)
            gateway = v, i++;
        else if (!strcmp(a, "--token") && v)
            token = v, i++;
        else if (!strcmp(a, "--name") && v)
            name = v, i++;
        else if (!strcmp(a, "--state-hz") && v && number(v, &state_hz) == 0)
            i++;
        else if (!strcmp(a, "--rtf") && v && number(v, &rtf) == 0)
            i++;
        else if (!strcmp(a, "--source") && v && number(v, &source) == 0)
            i++;
        else if (a[0] != '-' && n_pos < 3)
            pos[n_pos++] = a;
        else
            return usage();
    }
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
