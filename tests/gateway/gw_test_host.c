/* gw_test_host.c — a test-only server: an engine plus the gateway on a free
 * loopback port, for the protocol, browser and benchmark scripts. Prints
 * "PORT <n>" on stdout once listening, then runs until stdin closes, SIGTERM,
 * or --timeout seconds (so it can never outlive a crashed test).
 *
 * On stdin, the line "heap" is answered on stdout with "HEAP <bytes>": the
 * live heap of this process (heap_in_use.h), for the memory-bound tests.
 *
 *   gw_test_host [--config '<gateway json>'] [--timeout 60] [--workers 1]
 *                [--dds-domain N]
 *
 * --dds-domain: also join DDS domain N as a client, so the gateway serves
 * the local engine and every server of the domain (builds with DDS).
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include "catalog.h"
#include "engine.h"
#include "gateway.h"
#include "heap_in_use.h"
#include "test_cart.h"
#include "dds_client.h"

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

int main(int argc, char **argv)
{
    const char *cfg_text = "{\"port\": 0}";
    double timeout = 60;
    unsigned workers = 1;
    int domain = -1;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--config") == 0)
            cfg_text = argv[i + 1];
        else if (strcmp(argv[i], "--timeout") == 0)
            timeout = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--workers") == 0)
            workers = (unsigned)atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--dds-domain") == 0)
            domain = atoi(argv[i + 1]);
    }
    json_error_t je;
    json_t *cfg = json_loads(cfg_text, 0, &je);
    if (!cfg) {
        fprintf(stderr, "gw_test_host: bad --config: %s\n", je.text);
        return 2;
    }
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = workers;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    if (!e || fs_engine_start(e) != FS_OK) {
        fprintf(stderr, "gw_test_host: engine: %s\n", err);
        return 1;
    }
    fs_catalog_add(&test_cart_model);
    void *dds = NULL;
    if (domain >= 0) {
        dds = fs_dds_client_create(domain, NULL, true, err, sizeof err);
        if (!dds) {
            fprintf(stderr, "gw_test_host: dds: %s\n", err);
            return 1;
        }
    }
    fs_gateway *gw = fs_gateway_create(e, dds, cfg, err, sizeof err);
    json_decref(cfg);
    if (!gw || fs_gateway_start(gw, err, sizeof err) != 0) {
        fprintf(stderr, "gw_test_host: %s\n", err);
        fs_gateway_destroy(gw);
        fs_engine_destroy(e);
        return 1;
    }
    printf("PORT %d\n", fs_gateway_port(gw));
    fflush(stdout);
    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    struct timespec t0, t;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    while (!stop_flag) {
        struct pollfd p = {0, POLLIN, 0};
        if (poll(&p, 1, 100) > 0) {
            char buf[64];
            ssize_t n = read(0, buf, sizeof buf);
            if (n <= 0)
                break; /* the test closed our stdin: it is done */
            /* One request a line; the tests write one and wait for the
             * answer, so a line never straddles two reads. */
            for (ssize_t i = 0; i + 4 <= n; i++)
                if (!memcmp(buf + i, "heap", 4)) {
                    printf("HEAP %zu\n", heap_in_use_bytes());
                    fflush(stdout);
                }
        }
        clock_gettime(CLOCK_MONOTONIC, &t);
        if ((double)(t.tv_sec - t0.tv_sec) + 1e-9 * (double)(t.tv_nsec - t0.tv_nsec) > timeout) {
            fprintf(stderr, "gw_test_host: timeout, stopping\n");
            break;
        }
    }
    fs_gateway_destroy(gw);
    fs_engine_destroy(e);
    if (dds)
        fs_dds_client_destroy(dds);
    return 0;
}
