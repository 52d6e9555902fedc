/* latency_loop.c — fieldsim-latency over WebSocket with one event loop for
 * every controller (the default; --thread-per-client is the other way).
 *
 * Why: with a thread per controller, 100 controllers are 100 threads that
 * wake for every state and every send, on the same cores as the server. On
 * a 2-core host they queue for a core beside the gateway and the workers,
 * and that wait lands in the figure as if the server had been slow. One
 * thread that waits on every socket at once (epoll) and on the next due
 * send (a timerfd) does the same work with one runnable thread, so the
 * measurement is of the server. The schedule, the timing points (just
 * before the send; after the batch of messages that showed the command
 * applied was read) and the accounting are those of the threaded rig
 * (latency.c), so the two can be compared back to back.
 */
#include "latency_rig.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "lat_timers.h"

/* One controller's progress through its commands. */
typedef struct slot {
    int sent;      /* commands sent so far */
    int waiting;   /* a command is out: its state is awaited until `deadline` */
    int closed;    /* the connection failed: the rest are lost */
    double t_next; /* when the next command goes (the schedule) */
    double t0;     /* when the outstanding one went */
    double deadline;
    uint64_t seq;
} slot;

static void arm(int tfd, double when)
{
    struct itimerspec its = {0};
    if (when < 1e-9)
        when = 1e-9; /* 0 would disarm */
    its.it_value.tv_sec = (time_t)when;
    its.it_value.tv_nsec = (long)((when - (double)its.it_value.tv_sec) * 1e9);
    timerfd_settime(tfd, TFD_TIMER_ABSTIME, &its, NULL);
}

/* The command is done (seen, lost or abandoned): schedule the next or retire. */
static void next_or_done(lat_timers *q, slot *s, int i, int commands)
{
    s->waiting = 0;
    if (s->sent < commands && !s->closed)
        lat_timers_set(q, i, s->t_next);
    else
        lat_timers_remove(q, i);
}

int lat_ws_loop(run_shared *sh, ctl *cs, int n, char *err, size_t errlen)
{
    const opts *o = sh->o;
    slot *sl = calloc((size_t)n, sizeof *sl);
    rig_samples mine = {0};
    lat_timers q = {0};
    int ep = epoll_create1(EPOLL_CLOEXEC);
    int tfd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    int rc = -1;
    if (!sl || ep < 0 || tfd < 0 || lat_timers_init(&q, n) != 0) {
        snprintf(err, errlen, "event loop: cannot set up (epoll, timerfd, memory)");
        goto out;
    }
    struct epoll_event ev = {.events = EPOLLIN, .data.u32 = (uint32_t)n};
    if (epoll_ctl(ep, EPOLL_CTL_ADD, tfd, &ev) != 0)
        goto fail_ctl;
    double start = fs_wsc_now();
    for (int i = 0; i < n; i++) {
        if (lat_ws_fd(&cs[i]) < 0) /* set-up failed: counted there */
            continue;
        ev = (struct epoll_event){.events = EPOLLIN, .data.u32 = (uint32_t)i};
        if (epoll_ctl(ep, EPOLL_CTL_ADD, lat_ws_fd(&cs[i]), &ev) != 0)
            goto fail_ctl;
        sl[i].t_next = lat_first_send(&cs[i], start);
        lat_timers_set(&q, i, sl[i].t_next);
    }
    struct epoll_event evs[64];
    while (lat_timers_first(&q) >= 0) {
        /* Due sends and expired waits first, then sleep until the next one
         * or until a socket has something. */
        int i;
        double now = fs_wsc_now();
        while ((i = lat_timers_first(&q)) >= 0 && q.when[i] <= now) {
            slot *s = &sl[i];
            if (s->waiting) { /* no state showed it within --timeout */
                sh->lost++;
                next_or_done(&q, s, i, o->commands);
                continue;
            }
            s->seq++;
            s->sent++;
            s->t_next = lat_next_send(&cs[i], s->t_next);
            s->t0 = fs_wsc_now();
            if (lat_ws_send(&cs[i], s->seq) != 0) {
                sh->lost += (unsigned)(o->commands - s->sent + 1);
                s->closed = 1;
                next_or_done(&q, s, i, o->commands);
                continue;
            }
            s->waiting = 1;
            s->deadline = s->t0 + o->timeout;
            lat_timers_set(&q, i, s->deadline);
            now = fs_wsc_now();
        }
        if ((i = lat_timers_first(&q)) < 0)
            break;
        arm(tfd, q.when[i]);
        int k = epoll_wait(ep, evs, (int)(sizeof evs / sizeof evs[0]), -1);
        for (int e = 0; e < k; e++) {
            int j = (int)evs[e].data.u32;
            if (j == n) { /* the timer: handled at the top */
                uint64_t ticks;
                ssize_t r = read(tfd, &ticks, sizeof ticks);
                (void)r;
                continue;
            }
            slot *s = &sl[j];
            if (s->closed)
                continue;
            if (lat_ws_poll(&cs[j]) < 0) {
                s->closed = 1;
                epoll_ctl(ep, EPOLL_CTL_DEL, lat_ws_fd(&cs[j]), NULL);
                sh->lost += (unsigned)(o->commands - s->sent + (s->waiting ? 1 : 0));
                next_or_done(&q, s, j, o->commands);
                continue;
            }
            if (s->waiting && atomic_load(&cs[j].seen_seq) >= s->seq) {
                double t1 = fs_wsc_now();
                rig_samples_add(&mine, t1 - s->t0);
                if (o->hops)
                    lat_hops_note(&cs[j], s->seq, s->t0, t1);
                next_or_done(&q, s, j, o->commands);
            }
        }
    }
    rig_samples_merge(&sh->lat, &mine);
    rc = 0;
    goto out;
fail_ctl:
    snprintf(err, errlen, "event loop: epoll_ctl failed");
out:
    rig_samples_free(&mine);
    if (q.n)
        lat_timers_fini(&q);
    if (tfd >= 0)
        close(tfd);
    if (ep >= 0)
        close(ep);
    free(sl);
    return rc;
}
