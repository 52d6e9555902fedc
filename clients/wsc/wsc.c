/* wsc.c — the synchronous WebSocket client of wsc.h. */
#include "wsc.h"

#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#define WSC_MAX_MESSAGE (64u << 20) /* larger incoming messages fail the connection */

struct fs_wsc {
    int fd;
    int close_code;
    int failed;
    unsigned char *in; /* received, not yet parsed bytes */
    size_t in_len, in_cap;
    unsigned char *msg; /* reassembled message (+ NUL) */
    size_t msg_len, msg_cap;
    int in_fragmented;
    uint32_t rng;
};

double fs_wsc_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

/* xorshift32: masking keys need not be secret here, only varied. */
static uint32_t next_rand(fs_wsc *c)
{
    uint32_t x = c->rng;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return c->rng = x ? x : 0x9e3779b9u;
}

static void base64(const unsigned char *in, size_t n, char *out)
{
    static const char T[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)in[i] << 16;
        if (i + 1 < n)
            v |= (uint32_t)in[i + 1] << 8;
        if (i + 2 < n)
            v |= in[i + 2];
        out[o++] = T[(v >> 18) & 63];
        out[o++] = T[(v >> 12) & 63];
        out[o++] = i + 1 < n ? T[(v >> 6) & 63] : '=';
        out[o++] = i + 2 < n ? T[v & 63] : '=';
    }
    out[o] = 0;
}

static int write_all(fs_wsc *c, const void *data, size_t len)
{
    const unsigned char *p = data;
    while (len > 0) {
        ssize_t n = send(c->fd, p, len, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            c->failed = 1;
            return -1;
        }
        p += n;
        len -= (size_t)n;
    }
    return 0;
}

/* Read what is available within timeout into c->in. 1 read, 0 timeout, -1 closed. */
static int fill(fs_wsc *c, double timeout_s)
{
    struct pollfd pfd = {.fd = c->fd, .events = POLLIN};
    int ms = timeout_s <= 0 ? 0 : (int)(timeout_s * 1000 + 0.999);
    int r = poll(&pfd, 1, ms);
    if (r < 0)
        return errno == EINTR ? 0 : -1;
    if (r == 0)
        return 0;
    if (c->in_cap - c->in_len < 65536) {
        size_t cap = c->in_cap ? c->in_cap * 2 : 131072;
        unsigned char *p = realloc(c->in, cap);
        if (!p)
            return -1;
        c->in = p;
        c->in_cap = cap;
    }
    ssize_t n = recv(c->fd, c->in + c->in_len, c->in_cap - c->in_len, 0);
    if (n < 0 && (errno == EINTR || errno == EAGAIN))
        return 0;
    if (n <= 0)
        return -1;
    c->in_len += (size_t)n;
    return 1;
}

static int connect_tcp(const char *host, int port, double timeout_s, char *err, size_t errlen)
{
    char ps[16];
    snprintf(ps, sizeof ps, "%d", port);
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM}, *res = NULL;
    int rc = getaddrinfo(host, ps, &hints, &res);
    if (rc != 0)
        return fail(err, errlen, "%s: %s", host, gai_strerror(rc));
    int fd = -1;
    for (struct addrinfo *a = res; a && fd < 0; a = a->ai_next) {
        fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0)
            continue;
        struct timeval tv = {(time_t)timeout_s, (long)((timeout_s - (long)timeout_s) * 1e6)};
        setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
        if (connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
            close(fd);
            fd = -1;
        }
    }
    freeaddrinfo(res);
    if (fd < 0)
        return fail(err, errlen, "connect %s:%d: %s", host, port, strerror(errno));
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
}

fs_wsc *fs_wsc_from_fd(int fd)
{
    fs_wsc *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->fd = fd;
    c->rng = (uint32_t)fd * 2654435761u + 1;
    return c;
}

fs_wsc *fs_wsc_open(const char *host, int port, const char *path, const char *subprotocol,
                    double timeout_s, char *err, size_t errlen)
{
    fs_wsc *c = calloc(1, sizeof *c);
    if (!c) {
        fail(err, errlen, "out of memory");
        return NULL;
    }
    c->rng = (uint32_t)(fs_wsc_now() * 1e6) ^ (uint32_t)getpid() ^ (uint32_t)(uintptr_t)c;
    c->fd = connect_tcp(host, port, timeout_s, err, errlen);
    if (c->fd < 0) {
        free(c);
        return NULL;
    }
    unsigned char key[16];
    for (int i = 0; i < 16; i++)
        key[i] = (unsigned char)next_rand(c);
    char key64[32], req[1024];
    base64(key, sizeof key, key64);
    int n = snprintf(req, sizeof req,
                     "GET %s HTTP/1.1\r\nHost: %s:%d\r\nUpgrade: websocket\r\n"
                     "Connection: Upgrade\r\nSec-WebSocket-Key: %s\r\n"
                     "Sec-WebSocket-Version: 13\r\n%s%s%s\r\n",
                     path ? path : "/", host, port, key64,
                     subprotocol ? "Sec-WebSocket-Protocol: " : "", subprotocol ? subprotocol : "",
                     subprotocol ? "\r\n" : "");
    if (n <= 0 || (size_t)n >= sizeof req || write_all(c, req, (size_t)n) != 0) {
        fail(err, errlen, "handshake: send failed");
        goto bad;
    }
    double deadline = fs_wsc_now() + timeout_s;
    unsigned char *end = NULL;
    while (!end) {
        double left = deadline - fs_wsc_now();
        if (left <= 0) {
            fail(err, errlen, "handshake: no answer within %.1f s", timeout_s);
            goto bad;
        }
        if (fill(c, left) < 0) {
            fail(err, errlen, "handshake: connection closed");
            goto bad;
        }
        for (size_t i = 0; i + 3 < c->in_len && !end; i++)
            if (memcmp(c->in + i, "\r\n\r\n", 4) == 0)
                end = c->in + i + 4;
        if (!end && c->in_len > 16384) {
            fail(err, errlen, "handshake: header too long");
            goto bad;
        }
    }
    size_t hlen = (size_t)(end - c->in);
    char *hdr = malloc(hlen + 1);
    if (!hdr)
        goto bad;
    memcpy(hdr, c->in, hlen);
    hdr[hlen] = 0;
    int ok = strncmp(hdr, "HTTP/1.1 101", 12) == 0;
    if (ok && subprotocol) {
        /* Header names are case-insensitive; lws sends lower case. */
        ok = 0;
        for (char *p = hdr; *p; p++)
            if (strncasecmp(p, "\nsec-websocket-protocol:", 24) == 0)
                ok = strstr(p + 24, subprotocol) != NULL;
    }
    if (!ok) {
        char *eol = strstr(hdr, "\r\n");
        if (eol)
            *eol = 0;
        fail(err, errlen, "handshake refused: %.120s", hdr);
        free(hdr);
        goto bad;
    }
    free(hdr);
    memmove(c->in, end, c->in_len - hlen);
    c->in_len -= hlen;
    return c;
bad:
    fs_wsc_abort(c);
    return NULL;
}

int fs_wsc_send_frame(fs_wsc *c, int opcode, int fin, const void *data, size_t len)
{
    if (c->failed)
        return -1;
    unsigned char h[14];
    size_t hl = 0;
    h[hl++] = (unsigned char)((fin ? 0x80 : 0) | (opcode & 0x0f));
    if (len < 126) {
        h[hl++] = (unsigned char)(0x80 | len);
    } else if (len <= 0xffff) {
        h[hl++] = 0x80 | 126;
        h[hl++] = (unsigned char)(len >> 8);
        h[hl++] = (unsigned char)len;
    } else {
        h[hl++] = 0x80 | 127;
        for (int i = 7; i >= 0; i--)
            h[hl++] = (unsigned char)((uint64_t)len >> (8 * i));
    }
    uint32_t m = next_rand(c);
    unsigned char mask[4] = {(unsigned char)(m >> 24), (unsigned char)(m >> 16),
                             (unsigned char)(m >> 8), (unsigned char)m};
    memcpy(h + hl, mask, 4);
    hl += 4;
    unsigned char stackbuf[4096];
    unsigned char *buf = hl + len <= sizeof stackbuf ? stackbuf : malloc(hl + len);
    if (!buf)
        return -1;
    memcpy(buf, h, hl);
    const unsigned char *d = data;
    for (size_t i = 0; i < len; i++)
        buf[hl + i] = d[i] ^ mask[i & 3];
    int rc = write_all(c, buf, hl + len);
    if (buf != stackbuf)
        free(buf);
    return rc;
}

int fs_wsc_send_text(fs_wsc *c, const char *text, size_t len)
{
    return fs_wsc_send_frame(c, 0x1, 1, text, len);
}

int fs_wsc_send_raw(fs_wsc *c, const void *data, size_t len)
{
    return c->failed ? -1 : write_all(c, data, len);
}

/* Parse one frame from c->in. 1 = a complete data message is in c->msg,
 * 0 = need more bytes (or a control frame was handled), -1 = closed/failed. */
static int parse_one(fs_wsc *c, int *progressed)
{
    *progressed = 0;
    if (c->in_len < 2)
        return 0;
    const unsigned char *p = c->in;
    int fin = p[0] & 0x80, op = p[0] & 0x0f;
    uint64_t len = p[1] & 0x7f;
    size_t hl = 2;
    if (p[1] & 0x80)
        return -1; /* a server must not mask */
    if (len == 126) {
        if (c->in_len < 4)
            return 0;
        len = ((uint64_t)p[2] << 8) | p[3];
        hl = 4;
    } else if (len == 127) {
        if (c->in_len < 10)
            return 0;
        len = 0;
        for (int i = 0; i < 8; i++)
            len = (len << 8) | p[2 + i];
        hl = 10;
    }
    if (len > WSC_MAX_MESSAGE)
        return -1;
    if (c->in_len < hl + len)
        return 0;
    const unsigned char *payload = p + hl;
    size_t plen = (size_t)len;
    int result = 0;
    if (op == 0x8) { /* close */
        c->close_code = plen >= 2 ? (payload[0] << 8) | payload[1] : 1005;
        result = -1;
    } else if (op == 0x9) { /* ping -> pong with the same payload */
        if (fs_wsc_send_frame(c, 0xA, 1, payload, plen) != 0)
            result = -1;
    } else if (op == 0xA) {
        /* pong: nothing to do */
    } else if (op == 0x0 || op == 0x1 || op == 0x2) {
        if (op != 0 && !c->in_fragmented)
            c->msg_len = 0;
        if (c->msg_len + plen + 1 > c->msg_cap) {
            size_t cap = (c->msg_len + plen + 1) * 2;
            unsigned char *m = realloc(c->msg, cap);
            if (!m)
                return -1;
            c->msg = m;
            c->msg_cap = cap;
        }
        if (c->msg_len + plen > WSC_MAX_MESSAGE)
            return -1;
        memcpy(c->msg + c->msg_len, payload, plen);
        c->msg_len += plen;
        c->msg[c->msg_len] = 0;
        c->in_fragmented = !fin;
        result = fin ? 1 : 0;
    } else {
        result = -1; /* reserved opcode */
    }
    memmove(c->in, c->in + hl + plen, c->in_len - hl - plen);
    c->in_len -= hl + plen;
    *progressed = 1;
    return result;
}

int fs_wsc_recv(fs_wsc *c, double timeout_s, const char **msg, size_t *len)
{
    if (c->failed)
        return -1;
    double deadline = fs_wsc_now() + timeout_s;
    for (;;) {
        int progressed = 1;
        while (progressed) {
            int r = parse_one(c, &progressed);
            if (r < 0) {
                c->failed = 1;
                return -1;
            }
            if (r == 1) {
                *msg = (const char *)c->msg;
                *len = c->msg_len;
                return 1;
            }
        }
        double left = deadline - fs_wsc_now();
        int r = fill(c, left > 0 ? left : 0);
        if (r < 0) {
            c->failed = 1;
            return -1;
        }
        if (r == 0 && fs_wsc_now() >= deadline)
            return 0;
    }
}

int fs_wsc_fd(const fs_wsc *c)
{
    return c->fd;
}
size_t fs_wsc_buffered(const fs_wsc *c)
{
    return c->in_len;
}
int fs_wsc_close_code(const fs_wsc *c)
{
    return c->close_code;
}

void fs_wsc_abort(fs_wsc *c)
{
    if (!c)
        return;
    if (c->fd >= 0)
        close(c->fd);
    free(c->in);
    free(c->msg);
    free(c);
}

void fs_wsc_close(fs_wsc *c)
{
    if (!c)
        return;
    if (!c->failed) {
        unsigned char code[2] = {1000 >> 8, 1000 & 0xff};
        fs_wsc_send_frame(c, 0x8, 1, code, 2);
    }
    fs_wsc_abort(c);
}
