/* rig_proc.h — a process's resident memory and CPU time from /proc/<pid>
 * (Linux), sampled by the soak rig to watch the server.
 *
 * Units: bytes, seconds. Threading: pure reads of /proc; reentrant.
 */
#ifndef FS_RIG_PROC_H
#define FS_RIG_PROC_H

#include <stdint.h>
#include <sys/types.h>

typedef struct rig_proc_sample {
    double wall;      /* CLOCK_MONOTONIC, s */
    uint64_t rss;     /* VmRSS, bytes */
    double cpu;       /* utime + stime since the process started, s */
    unsigned threads; /* Threads: */
    /* starttime (clock ticks after boot): with the pid, names one process
     * even after its pid is reused. */
    unsigned long long start_ticks;
} rig_proc_sample;

/* 0, or -1 when the process is gone (or /proc unreadable). */
int rig_proc_read(pid_t pid, rig_proc_sample *out);

/* CPU use between two samples as a fraction of one core (1.0 = one core busy). */
double rig_proc_cpu_share(const rig_proc_sample *a, const rig_proc_sample *b);

#endif
