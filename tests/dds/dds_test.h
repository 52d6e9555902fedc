/* dds_test.h — helpers for the DDS tests: a private domain id per test
 * process, monotonic time, sleeping, child processes, glibc's heap count. */
#ifndef FS_DDS_TEST_H
#define FS_DDS_TEST_H

#include <malloc.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "dds_domain.h"

/* A domain id no other process on this host uses (claimed by a lock file,
 * dds_domain.h), so concurrent test runs (several engineers, ctest -j) do
 * not see each other. FIELDSIM_TEST_DOMAIN overrides it. */
static inline int fs_test_domain(void)
{
    const char *env = getenv("FIELDSIM_TEST_DOMAIN");
    if (env)
        return atoi(env);
    return fs_dds_private_domain();
}

static inline double fs_test_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline void fs_test_sleep(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

/* Bytes glibc's allocator has handed out and not got back (mallinfo2):
 * the witness of the memory-bound tests. AddressSanitizer replaces that
 * allocator, so under it (FS_UNDER_ASAN) those tests skip, visibly. */
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FS_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FS_UNDER_ASAN 1
#endif
/* ThreadSanitizer replaces it too (mallinfo2 then counts nothing). */
#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define FS_UNDER_TSAN 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define FS_UNDER_TSAN 1
#endif

static inline size_t fs_test_heap_bytes(void)
{
    struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}

/* Start a child that dies with this test process (PR_SET_PDEATHSIG), so a
 * test that crashes or times out leaves no server running behind it. */
static inline pid_t fs_test_spawn(const char *const argv[], int quiet)
{
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent)
            _exit(127);
        if (quiet) {
            FILE *f = freopen("/dev/null", "w", stdout);
            (void)f;
        }
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    return pid;
}

static inline int fs_test_wait_exit(pid_t pid, double timeout)
{
    double end = fs_test_now() + timeout;
    int st;
    while (fs_test_now() < end) {
        pid_t r = waitpid(pid, &st, WNOHANG);
        if (r == pid)
            return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        fs_test_sleep(0.02);
    }
    kill(pid, SIGKILL);
    waitpid(pid, &st, 0);
    return -1;
}

#endif
