/* engine_test_util.h — helpers shared by the engine tests: polling waits
 * with generous timeouts (the machine is shared and loaded; tests assert on
 * counts and states, never on durations) and toy-model shortcuts. */
#ifndef FS_ENGINE_TEST_UTIL_H
#define FS_ENGINE_TEST_UTIL_H

#include <time.h>

#include "engine.h"
#include "toy_model.h"

/* Generous: a wait that needs this long means something is broken. */
#define WAIT_S 30.0

static inline double now_s(void)
{
    return (double)fs_engine_now_ns() * 1e-9;
}

static inline void sleep_ms(double ms)
{
    struct timespec ts = {(time_t)(ms / 1000), (long)((ms - 1000.0 * (time_t)(ms / 1000)) * 1e6)};
    nanosleep(&ts, NULL);
}

/* Evaluate cond every millisecond until true or timeout; ok = 1 if true. */
#define WAIT_UNTIL(cond, timeout_s, ok)                                                            \
    do {                                                                                           \
        double wait_end_ = now_s() + (timeout_s);                                                  \
        (ok) = 0;                                                                                  \
        for (;;) {                                                                                 \
            if (cond) {                                                                            \
                (ok) = 1;                                                                          \
                break;                                                                             \
            }                                                                                      \
            if (now_s() > wait_end_)                                                               \
                break;                                                                             \
            sleep_ms(1);                                                                           \
        }                                                                                          \
    } while (0)

static inline fs_instance_info info_of(fs_engine *e, fs_instance_id id)
{
    fs_instance_info info = {0};
    fs_engine_instance_info(e, id, &info);
    return info;
}

/* The last published observation (zeros if none). */
static inline toy_obs obs_of(fs_engine *e, fs_instance_id id, fs_state_record *rec_out)
{
    toy_obs o = {0};
    fs_state_record rec = {0};
    fs_engine_snapshot(e, id, &rec, &o, sizeof o);
    if (rec_out)
        *rec_out = rec;
    return o;
}

/* Wait until the snapshot shows step `step`; returns its observation. */
static inline toy_obs obs_at_step(fs_engine *e, fs_instance_id id, uint64_t step,
                                  fs_state_record *rec_out)
{
    fs_state_record rec = {0};
    toy_obs o = {0};
    double end = now_s() + WAIT_S;
    do {
        o = obs_of(e, id, &rec);
        if (rec.step == step && rec.obs)
            break;
        sleep_ms(1);
    } while (now_s() < end);
    if (rec_out)
        *rec_out = rec;
    return o;
}

static inline toy_params toy_default_params(void)
{
    toy_params p;
    toy_model.params_default(&p);
    return p;
}

static inline fs_engine *engine_with_workers(unsigned n)
{
    fs_engine_config c;
    fs_engine_config_default(&c);
    c.n_workers = n;
    c.max_instances = 256;
    return fs_engine_create(&c, NULL, 0);
}

#endif
