/* rig_server.h — start a private fieldsimd for a rig or a test: a free
 * loopback port for the gateway, a private DDS domain id, the loopback
 * Cyclone config; stopped by rig_server_stop, and by the kernel if the rig
 * dies first (PR_SET_PDEATHSIG), so no test server outlives its test.
 *
 * Ownership: the caller owns the rig_server struct (plain values).
 * Threading: control thread only. Times in seconds.
 */
#ifndef FS_RIG_SERVER_H
#define FS_RIG_SERVER_H

#include <stddef.h>
#include <sys/types.h>

typedef struct rig_server {
    pid_t pid;
    int port;      /* gateway port (127.0.0.1) */
    int domain;    /* DDS domain id */
    char log[256]; /* server stdout+stderr go here */
} rig_server;

/* A TCP port on 127.0.0.1 that was free a moment ago (bind to 0, read it
 * back, close). -1 on failure. */
int rig_free_port(void);

/* A DDS domain id no other process on this host uses, claimed for this
 * process's life (fs_dds_private_domain, dds_domain.h). */
int rig_private_domain(void);

/* Start `fieldsimd` (path) on s->port / s->domain when they are > 0 on
 * entry (a restart on the same address), else on a free port and a private
 * domain; with --port/--domain plus extra_args (NULL-ended,
 * may be NULL), e.g. {"--no-boot", NULL}; wait up to timeout_s until the
 * gateway accepts a WebSocket hello. log_path NULL = /dev/null.
 * 0, or -1 with a reason in err (the child is stopped). */
int rig_server_start(rig_server *s, const char *fieldsimd, const char *const *extra_args,
                     const char *log_path, double timeout_s, char *err, size_t errlen);

/* Where a rig's server log goes (never the current directory unless asked):
 * dir/<prefix>.server.log when dir is given (made if missing), else the
 * same name in a new temporary directory (mkdtemp under $TMPDIR or /tmp),
 * left in place for reading after the run. 0, or -1 with errno set. */
int rig_log_path(const char *dir, const char *prefix, char *out, size_t cap);

/* Still running? (reaps it if it exited; *status gets the wait status). */
int rig_server_alive(rig_server *s, int *status);

/* SIGTERM, wait up to timeout_s, then SIGKILL. Returns the exit status
 * (0 = clean exit), 128+signal if it was killed, -1 if it was not running. */
int rig_server_stop(rig_server *s, double timeout_s);

#endif
