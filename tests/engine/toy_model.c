/* toy_model.c — see toy_model.h. */
#include "toy_model.h"

#include <stddef.h>
#include <string.h>

static void params_default(void *p)
{
    toy_params *tp = p;
    tp->k = 100.0;
    tp->c = 2.0;
    tp->m = 1.0;
    tp->x0 = 0.1;
    tp->work = 0;
}

static int params_set(void *p, const char *key, double number, const char *text, char *err,
                      size_t errlen)
{
    (void)text;
    (void)err;
    (void)errlen;
    toy_params *tp = p;
    if (!strcmp(key, "work")) {
        tp->work = (uint32_t)number;
        return 0;
    }
    return -1;
}

static int params_finalize(void *p, char *err, size_t errlen)
{
    (void)p;
    (void)err;
    (void)errlen;
    return 0;
}

static void state_init(const void *p, void *s)
{
    const toy_params *tp = p;
    toy_state *ts = s;
    memset(ts, 0, sizeof *ts);
    ts->x = tp->x0;
}

static void command_neutral(const void *p, void *c)
{
    (void)p;
    memset(c, 0, sizeof(toy_command));
}

/* Hold: no force, the kick counter the state last acted on. */
static void hold(const void *p, const void *s, const void *last, void *c)
{
    (void)p;
    (void)last;
    toy_command *tc = c;
    memset(tc, 0, sizeof *tc);
    tc->kick = ((const toy_state *)s)->kick_seen;
}

static void step(const void *p, void *s, const void *c, double dt)
{
    const toy_params *tp = p;
    toy_state *ts = s;
    const toy_command *tc = c;
    if (tc->u_check != -tc->u)
        ts->torn++;
    if (tc->kick != ts->kick_seen) {
        ts->kicks += tc->kick - ts->kick_seen;
        ts->kick_seen = tc->kick;
    }
    double sink = ts->sink;
    for (uint32_t i = 0; i < tp->work; i++)
        sink = sink * 0.999999 + 1e-9 * (double)i;
    ts->sink = sink;
    double a = (tc->u - tp->k * ts->x - tp->c * ts->v) / tp->m;
    ts->v += a * dt; /* semi-implicit Euler */
    ts->x += ts->v * dt;
    ts->t += dt;
    ts->steps += 1.0;
}

static void observe(const void *p, const void *s, void *o)
{
    (void)p;
    const toy_state *ts = s;
    toy_obs *to = o;
    to->t = ts->t;
    to->steps = ts->steps;
    to->x = ts->x;
    to->v = ts->v;
    to->kicks = ts->kicks;
    to->torn = ts->torn;
}

static const fs_field command_fields[] = {
    {"u", FS_FIELD_F64, offsetof(toy_command, u), 1, "N", "force"},
    {"u_check", FS_FIELD_F64, offsetof(toy_command, u_check), 1, "N", "-u (torn detector)"},
    {"kick", FS_FIELD_U32, offsetof(toy_command, kick), 1, "", "kick event counter"},
};

static const fs_field obs_fields[] = {
    {"t", FS_FIELD_F64, offsetof(toy_obs, t), 1, "s", "model time"},
    {"steps", FS_FIELD_F64, offsetof(toy_obs, steps), 1, "1", "model steps"},
    {"x", FS_FIELD_F64, offsetof(toy_obs, x), 1, "m", "position"},
    {"v", FS_FIELD_F64, offsetof(toy_obs, v), 1, "m/s", "velocity"},
    {"kicks", FS_FIELD_U32, offsetof(toy_obs, kicks), 1, "", "kicks acted on"},
    {"torn", FS_FIELD_U32, offsetof(toy_obs, torn), 1, "", "torn commands seen"},
};

const fs_model toy_model = {
    .name = "toy",
    .params_size = sizeof(toy_params),
    .state_size = sizeof(toy_state),
    .command_size = sizeof(toy_command),
    .obs_size = sizeof(toy_obs),
    .params_default = params_default,
    .params_set = params_set,
    .params_finalize = params_finalize,
    .state_init = state_init,
    .command_neutral = command_neutral,
    .hold = hold,
    .step = step,
    .observe = observe,
    .command_fields = command_fields,
    .n_command_fields = sizeof command_fields / sizeof command_fields[0],
    .obs_fields = obs_fields,
    .n_obs_fields = sizeof obs_fields / sizeof obs_fields[0],
};
