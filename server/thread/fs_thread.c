/* fs_thread.c — thread names and real-time priority (fs_thread.h). */
#define _GNU_SOURCE /* pthread_setname_np */
#include "fs_thread.h"

#include <errno.h>
#include <sched.h>
#include <string.h>

void fs_thread_name(pthread_t t, const char *name)
{
    char shortened[16];
    strncpy(shortened, name, sizeof shortened - 1);
    shortened[sizeof shortened - 1] = 0;
    (void)pthread_setname_np(t, shortened);
}

int fs_thread_set_rt_priority(pthread_t t, int priority)
{
    if (priority < 0 || priority > 99)
        return EINVAL;
    if (priority == 0)
        return 0;
    struct sched_param sp = {.sched_priority = priority};
    return pthread_setschedparam(t, SCHED_FIFO, &sp);
}
