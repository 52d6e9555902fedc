/* rig_metrics.c — see rig_metrics.h. A few lines of HTTP/1.0 over a socket:
 * no library needed for one GET on loopback. */
#include "rig_metrics.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define PAGE_MAX (1 << 20) /* a /metrics page larger than this is not ours */

int rig_metric_parse(const char *page, const char *name, double *out)
{
    size_t n = strlen(name);
    for (const char *l = page; l && *l; l = strchr(l, '\n'), l = l ? l + 1 : NULL) {
        if (strncmp(l, name, n) != 0 || l[n] != ' ')
            continue; /* "# HELP", labelled samples and longer names */
        char *end;
        double v = strtod(l + n + 1, &end);
        if (end == l + n + 1)
            return -1;
        *out = v;
        return 0;
    }
    return -1;
}

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Wait for fd to be ready for ev until deadline; 0 ready, -1 timeout. */
static int wait_fd(int fd, short ev, double deadline)
{
    double left = deadline - mono_s();
    if (left <= 0)
        return -1;
    struct pollfd p = {fd, ev, 0};
    return poll(&p, 1, (int)(left * 1000) + 1) == 1 ? 0 : -1;
}

int rig_metric_get(const char *host, int port, const char *name, double timeout_s, double *out)
{
    char sport[16];
    snprintf(sport, sizeof sport, "%d", port);
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM}, *ai = NULL;
    if (getaddrinfo(host, sport, &hints, &ai) != 0 || !ai)
        return -1;
    int fd = socket(ai->ai_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    const double deadline = mono_s() + timeout_s;
    int rc = -1;
    char *page = NULL;
    if (fd < 0)
        goto out;
    if (connect(fd, ai->ai_addr, ai->ai_addrlen) != 0 && wait_fd(fd, POLLOUT, deadline) != 0)
        goto out;
    char req[256];
    int len = snprintf(req, sizeof req, "GET /metrics HTTP/1.0\r\nHost: %s:%d\r\n\r\n", host, port);
    if (send(fd, req, (size_t)len, MSG_NOSIGNAL) != len)
        goto out;
    page = malloc(PAGE_MAX + 1);
    size_t got = 0;
    while (page && got < PAGE_MAX && wait_fd(fd, POLLIN, deadline) == 0) {
        ssize_t k = recv(fd, page + got, PAGE_MAX - got, 0);
        if (k <= 0)
            break; /* HTTP/1.0: the server closes after the page */
        got += (size_t)k;
    }
    if (!page || got == 0)
        goto out;
    page[got] = 0;
    const char *body = strstr(page, "\r\n\r\n");
    if (strncmp(page, "HTTP/1.", 7) == 0 && strstr(page, " 200 ") && body)
        rc = rig_metric_parse(body + 4, name, out);
out:
    free(page);
    if (fd >= 0)
        close(fd);
    freeaddrinfo(ai);
    return rc;
}
