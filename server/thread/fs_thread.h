/* fs_thread.h — naming a server thread and giving it real-time priority.
 *
 * Why: the threads that carry an operator's commands and states between the
 * network and the engine (the gateway's service thread, the DDS adapter's
 * publisher thread) wait for a core like any other thread; on a busy host
 * that wait is the latency tail. SCHED_FIFO above the workers' priority
 * lets them run as soon as they have work. Names make them tell apart in
 * top -H, perf sched and /proc/PID/task/TID/comm.
 *
 * Threading: call from the thread that created `t` (or from `t`), before or
 * while it runs. No ownership.
 */
#ifndef FS_THREAD_H
#define FS_THREAD_H

#include <pthread.h>

/* Name thread t (at most 15 characters are kept; best effort: the name is
 * for tools only). */
void fs_thread_name(pthread_t t, const char *name);

/* priority 0: leave t at normal scheduling; 1..99: SCHED_FIFO at that
 * priority. Returns 0, or an errno value (EPERM without CAP_SYS_NICE,
 * EINVAL for a priority outside 0..99). */
int fs_thread_set_rt_priority(pthread_t t, int priority);

#endif
