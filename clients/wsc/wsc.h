/* wsc.h — a small synchronous WebSocket client (RFC 6455), for the rigs and
 * the native joystick station.
 *
 * Why not libwebsockets' client: the rigs need a connection they can drive
 * from a plain loop with an explicit timeout (poll on one fd), use in forked
 * children, stop reading on purpose, and abuse on purpose (raw bytes,
 * oversized and malformed frames). A blocking socket and ~300 lines do all
 * that with nothing hidden. The server side is libwebsockets (the gateway);
 * its protocol tests use Python's websockets, a client that is not ours.
 *
 * Scope: ws:// only (no TLS), text and binary messages, fragmentation on
 * receive, automatic pong to ping, close handshake. The Sec-WebSocket-Accept
 * value is not verified (the rigs talk to their own loopback server; the
 * 101 status and the subprotocol are checked).
 *
 * Ownership: fs_wsc_open returns a connection the caller frees with
 * fs_wsc_close. A message returned by fs_wsc_recv points into the
 * connection's buffer and stays valid until the next call on it.
 * Threading: one thread per connection at a time (no locking inside).
 * Times in seconds.
 */
#ifndef FS_WSC_H
#define FS_WSC_H

#include <stddef.h>
#include <stdint.h>

typedef struct fs_wsc fs_wsc;

/* Connect to ws:// host:port path asking for `subprotocol` (NULL = none) and
 * wait up to timeout_s for the handshake. NULL with a reason in err. */
fs_wsc *fs_wsc_open(const char *host, int port, const char *path, const char *subprotocol,
                    double timeout_s, char *err, size_t errlen);

/* Wrap an already connected, already upgraded socket (tests drive the
 * framing over a socketpair). NULL when out of memory. */
fs_wsc *fs_wsc_from_fd(int fd);

/* Send one text message (masked, as a client must). 0, or -1 when the
 * connection failed (then only fs_wsc_close is useful). */
int fs_wsc_send_text(fs_wsc *c, const char *text, size_t len);

/* Send one frame with a chosen opcode and FIN bit (fault injection:
 * continuation without a start, control frames > 125 bytes, ...). */
int fs_wsc_send_frame(fs_wsc *c, int opcode, int fin, const void *data, size_t len);

/* Write bytes as they are, no framing (fault injection). */
int fs_wsc_send_raw(fs_wsc *c, const void *data, size_t len);

/* Wait up to timeout_s (0 = just look) for one complete data message.
 * Returns 1 with *msg and *len set (NUL-terminated for convenience), 0 on
 * timeout, -1 when the peer closed or the connection failed (the close code
 * from the peer, if any, is in fs_wsc_close_code). Pings are answered here. */
int fs_wsc_recv(fs_wsc *c, double timeout_s, const char **msg, size_t *len);

/* The socket, for poll() over many connections (readable = call recv). */
int fs_wsc_fd(const fs_wsc *c);
/* Bytes already buffered (a recv may succeed without the fd being readable). */
size_t fs_wsc_buffered(const fs_wsc *c);
/* Close code the peer sent (1000, 1008, 1009, ...), or 0. */
int fs_wsc_close_code(const fs_wsc *c);

/* Send a close frame (best effort), close the socket, free. NULL ok. */
void fs_wsc_close(fs_wsc *c);
/* Close the socket without a close frame (a vanished peer). NULL ok. */
void fs_wsc_abort(fs_wsc *c);

/* CLOCK_MONOTONIC in seconds. */
double fs_wsc_now(void);

#endif
