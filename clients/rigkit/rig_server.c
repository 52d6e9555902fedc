/* rig_server.c — see rig_server.h. */
#include "rig_server.h"

#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "dds_domain.h"
#include "gwc.h"

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

int rig_free_port(void)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0)
        return -1;
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = 0};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    int port = -1;
    if (bind(fd, (struct sockaddr *)&a, sizeof a) == 0 &&
        getsockname(fd, (struct sockaddr *)&a, &len) == 0)
        port = ntohs(a.sin_port);
    close(fd);
    return port;
}

int rig_private_domain(void)
{
    return fs_dds_private_domain(); /* claimed for this rig's life: dds_domain.h */
}

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

int rig_log_path(const char *dir, const char *prefix, char *out, size_t cap)
{
    char tmp[200];
    if (!dir || !*dir) {
        const char *base = getenv("TMPDIR");
        snprintf(tmp, sizeof tmp, "%s/%s.XXXXXX", base && *base ? base : "/tmp", prefix);
        if (!mkdtemp(tmp))
            return -1;
        dir = tmp;
    } else if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        return -1;
    }
    if ((size_t)snprintf(out, cap, "%s/%s.server.log", dir, prefix) >= cap) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return 0;
}

int rig_server_alive(rig_server *s, int *status)
{
    if (s->pid <= 0)
        return 0;
    int st = 0;
    pid_t r = waitpid(s->pid, &st, WNOHANG);
    if (r == 0)
        return 1;
    if (status)
        *status = st;
    s->pid = -1;
    return 0;
}

int rig_server_start(rig_server *s, const char *fieldsimd, const char *const *extra_args,
                     const char *log_path, double timeout_s, char *err, size_t errlen)
{
    int want_port = s->port, want_domain = s->domain;
    memset(s, 0, sizeof *s);
    s->port = want_port > 0 ? want_port : rig_free_port();
    s->domain = want_domain > 0 ? want_domain : rig_private_domain();
    if (s->port < 0)
        return fail(err, errlen, "no free port");
    snprintf(s->log, sizeof s->log, "%s", log_path ? log_path : "/dev/null");
    char port[16], domain[16];
    snprintf(port, sizeof port, "%d", s->port);
    snprintf(domain, sizeof domain, "%d", s->domain);
    const char *argv[48];
    int n = 0;
    argv[n++] = fieldsimd;
    argv[n++] = "--port";
    argv[n++] = port;
    argv[n++] = "--domain";
    argv[n++] = domain;
    for (int i = 0; extra_args && extra_args[i] && n < 46; i++)
        argv[n++] = extra_args[i];
    argv[n] = NULL;
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0)
        return fail(err, errlen, "fork: %s", strerror(errno));
    if (pid == 0) {
        /* The server must not outlive the rig that started it. */
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent)
            _exit(127);
        int fd = open(s->log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        execv(fieldsimd, (char *const *)argv);
        fprintf(stderr, "exec %s: %s\n", fieldsimd, strerror(errno));
        _exit(127);
    }
    s->pid = pid;
    double deadline = fs_wsc_now() + timeout_s;
    char e2[256] = "";
    while (fs_wsc_now() < deadline) {
        int st;
        if (!rig_server_alive(s, &st))
            return fail(err, errlen, "fieldsimd exited during start-up (status %d; log %s)",
                        WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), s->log);
        fs_gwc *g = fs_gwc_open("127.0.0.1", s->port, NULL, NULL, 1.0, e2, sizeof e2);
        if (g) {
            fs_gwc_close(g);
            return 0;
        }
        sleep_s(0.05);
    }
    rig_server_stop(s, 2);
    return fail(err, errlen, "fieldsimd not ready within %.0f s (%s; log %s)", timeout_s, e2,
                s->log);
}

int rig_server_stop(rig_server *s, double timeout_s)
{
    if (s->pid <= 0)
        return -1;
    kill(s->pid, SIGTERM);
    double deadline = fs_wsc_now() + timeout_s;
    int st = 0;
    for (;;) {
        pid_t r = waitpid(s->pid, &st, WNOHANG);
        if (r == s->pid)
            break;
        if (r < 0) {
            s->pid = -1;
            return -1;
        }
        if (fs_wsc_now() > deadline) {
            kill(s->pid, SIGKILL);
            waitpid(s->pid, &st, 0);
            break;
        }
        sleep_s(0.01);
    }
    s->pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}
