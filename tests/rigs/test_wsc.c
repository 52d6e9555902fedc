/* test_wsc.c — the rigs' WebSocket client framing (clients/wsc/wsc.h) over a
 * socketpair, against frames built here byte by byte from RFC 6455 §5.2:
 * masked client frames decode to what was sent (7-bit, 16-bit and 64-bit
 * lengths), a fragmented server message is reassembled, a ping is answered
 * with a pong carrying the same payload, a close frame ends the connection
 * with its code, and a masked server frame (forbidden) fails it. */
#include "fs_test.h"

#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "wsc.h"

static int g_peer; /* the "server" end */
static fs_wsc *g_c;

static int setup(void **st)
{
    (void)st;
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0)
        return -1;
    g_peer = sv[1];
    g_c = fs_wsc_from_fd(sv[0]);
    return g_c ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    fs_wsc_abort(g_c);
    close(g_peer);
    return 0;
}

static void read_n(int fd, unsigned char *buf, size_t n)
{
    size_t got = 0;
    while (got < n) {
        ssize_t r = read(fd, buf + got, n - got);
        assert_true(r > 0);
        got += (size_t)r;
    }
}

/* Read one client frame from the peer and unmask it (RFC 6455 §5.3). */
static unsigned char *read_client_frame(int *opcode, int *fin, size_t *len)
{
    unsigned char h[2];
    read_n(g_peer, h, 2);
    *fin = (h[0] & 0x80) != 0;
    *opcode = h[0] & 0x0f;
    assert_true(h[1] & 0x80); /* a client must mask */
    uint64_t n = h[1] & 0x7f;
    if (n == 126) {
        unsigned char e[2];
        read_n(g_peer, e, 2);
        n = ((uint64_t)e[0] << 8) | e[1];
    } else if (n == 127) {
        unsigned char e[8];
        read_n(g_peer, e, 8);
        n = 0;
        for (int i = 0; i < 8; i++)
            n = (n << 8) | e[i];
    }
    unsigned char mask[4];
    read_n(g_peer, mask, 4);
    unsigned char *p = malloc(n + 1);
    read_n(g_peer, p, (size_t)n);
    for (uint64_t i = 0; i < n; i++)
        p[i] ^= mask[i % 4];
    p[n] = 0;
    *len = (size_t)n;
    return p;
}

static void test_client_frames_are_masked_and_decode(void **st)
{
    (void)st;
    static const size_t sizes[] = {0, 5, 125, 126, 65535, 65536, 200000};
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        size_t n = sizes[k];
        char *msg = malloc(n + 1);
        for (size_t i = 0; i < n; i++)
            msg[i] = (char)('a' + (i * 7 + k) % 26);
        /* The peer reads while we write (a large frame exceeds the socket buffer). */
        pid_t pid = fork();
        if (pid == 0) {
            _exit(fs_wsc_send_text(g_c, msg, n) == 0 ? 0 : 1);
        }
        int op, fin;
        size_t len;
        unsigned char *got = read_client_frame(&op, &fin, &len);
        int status;
        waitpid(pid, &status, 0);
        assert_int_equal(WEXITSTATUS(status), 0);
        assert_int_equal(op, 1);
        assert_true(fin);
        assert_int_equal(len, n);
        assert_memory_equal(got, msg, n);
        free(got);
        free(msg);
    }
}

static void test_fragmented_message_and_ping(void **st)
{
    (void)st;
    /* "Hel" (text, FIN=0), a ping "xy" between the fragments (control frames
     * may be interleaved), then "lo" (continuation, FIN=1). */
    static const unsigned char frames[] = {0x01, 3,   'H',  'e', 'l', 0x89, 2,
                                           'x',  'y', 0x80, 2,   'l', 'o'};
    assert_int_equal(write(g_peer, frames, sizeof frames), (ssize_t)sizeof frames);
    const char *m;
    size_t len;
    assert_int_equal(fs_wsc_recv(g_c, 2.0, &m, &len), 1);
    assert_int_equal(len, 5);
    assert_string_equal(m, "Hello");
    int op, fin;
    size_t plen;
    unsigned char *pong = read_client_frame(&op, &fin, &plen);
    assert_int_equal(op, 0xA);
    assert_int_equal(plen, 2);
    assert_memory_equal(pong, "xy", 2);
    free(pong);
    /* Nothing more: a timeout, not an error. */
    assert_int_equal(fs_wsc_recv(g_c, 0.05, &m, &len), 0);
}

static void test_close_code(void **st)
{
    (void)st;
    static const unsigned char close_frame[] = {0x88, 2, 1009 >> 8, 1009 & 0xff};
    assert_int_equal(write(g_peer, close_frame, sizeof close_frame), 4);
    const char *m;
    size_t len;
    assert_int_equal(fs_wsc_recv(g_c, 2.0, &m, &len), -1);
    assert_int_equal(fs_wsc_close_code(g_c), 1009);
}

static void test_masked_server_frame_fails(void **st)
{
    (void)st;
    static const unsigned char bad[] = {0x81, 0x82, 1, 2, 3, 4, 'a' ^ 1, 'b' ^ 2};
    assert_int_equal(write(g_peer, bad, sizeof bad), (ssize_t)sizeof bad);
    const char *m;
    size_t len;
    assert_int_equal(fs_wsc_recv(g_c, 2.0, &m, &len), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_client_frames_are_masked_and_decode, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fragmented_message_and_ping, setup, teardown),
        cmocka_unit_test_setup_teardown(test_close_code, setup, teardown),
        cmocka_unit_test_setup_teardown(test_masked_server_frame_fails, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
