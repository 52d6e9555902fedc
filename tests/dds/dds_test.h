/* dds_test.h — helpers for the DDS tests: a private domain id per test
 * process, monotonic time, sleeping. */
#ifndef FS_DDS_TEST_H
#define FS_DDS_TEST_H

#include <stdlib.h>
#include <time.h>
#include <unistd.h>

/* Domain ids 1..200, from the pid, so concurrent test runs (several
 * engineers, ctest -j) do not see each other. FIELDSIM_TEST_DOMAIN
 * overrides it. */
static inline int fs_test_domain(void)
{
    const char *env = getenv("FIELDSIM_TEST_DOMAIN");
    if (env)
        return atoi(env);
    return 1 + (int)(getpid() % 200);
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

#endif
