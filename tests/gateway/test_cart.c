/* test_cart.c — the test machine (see test_cart.h). */
#include "test_cart.h"

#include <stddef.h>
#include <stdio.h>
#include <string.h>

static void params_default(void *p)
{
    test_cart_params *c = p;
    c->mass = 10;
    c->damping = 5;
}

static int params_set(void *p, const char *key, double num, const char *text, char *err,
                      size_t errlen)
{
    test_cart_params *c = p;
    if (text) {
        snprintf(err, errlen, "%s takes a number", key);
        return -1;
    }
    if (strcmp(key, "mass") == 0)
        c->mass = num;
    else if (strcmp(key, "damping") == 0)
        c->damping = num;
    else {
        snprintf(err, errlen, "unknown parameter %s", key);
        return -1;
    }
    return 0;
}

static int params_finalize(void *p, char *err, size_t errlen)
{
    test_cart_params *c = p;
    if (!(c->mass > 0) || !(c->damping >= 0)) {
        snprintf(err, errlen, "mass must be > 0 and damping >= 0");
        return -1;
    }
    return 0;
}

static void state_init(const void *p, void *s)
{
    (void)p;
    memset(s, 0, sizeof(test_cart_state));
}

static void command_neutral(const void *p, void *cmd)
{
    (void)p;
    memset(cmd, 0, sizeof(test_cart_command));
}

/* Hold: no push, the set-point echo kept, the brake counter the state last
 * acted on (so no brake fires). */
static void hold(const void *p, const void *ss, const void *last, void *cmd)
{
    (void)p;
    test_cart_command *c = cmd;
    memset(c, 0, sizeof *c);
    if (last)
        memcpy(c->target, ((const test_cart_command *)last)->target, sizeof c->target);
    c->brake = ((const test_cart_state *)ss)->brakes_seen;
}

static void step(const void *pp, void *ss, const void *cc, double dt)
{
    const test_cart_params *p = pp;
    test_cart_state *s = ss;
    const test_cart_command *c = cc;
    if (c->brake != s->brakes_seen) {
        s->brakes_seen = c->brake;
        s->v = 0;
    }
    s->v += dt * (c->force - p->damping * s->v) / p->mass;
    s->x += dt * s->v;
}

/* observe() cannot see the command, so the command echo fields are filled
 * from the state only where the state has them; force/target read 0. */
static void observe(const void *p, const void *ss, void *oo)
{
    (void)p;
    const test_cart_state *s = ss;
    test_cart_obs *o = oo;
    memset(o, 0, sizeof *o);
    o->x = s->x;
    o->v = s->v;
    o->brakes = s->brakes_seen;
}

static const fs_field cmd_fields[] = {
    {"force", FS_FIELD_F64, offsetof(test_cart_command, force), 1, "N", "push"},
    {"target", FS_FIELD_F64, offsetof(test_cart_command, target), 2, "m", "set-point (echo)"},
    {"brake", FS_FIELD_U32, offsetof(test_cart_command, brake), 1, "", "brake event counter"},
};

static const fs_field obs_fields[] = {
    {"x", FS_FIELD_F64, offsetof(test_cart_obs, x), 1, "m", "position"},
    {"v", FS_FIELD_F64, offsetof(test_cart_obs, v), 1, "m/s", "velocity"},
    {"force", FS_FIELD_F64, offsetof(test_cart_obs, force), 1, "N", "unused (0)"},
    {"target", FS_FIELD_F64, offsetof(test_cart_obs, target), 2, "m", "unused (0)"},
    {"brakes", FS_FIELD_U32, offsetof(test_cart_obs, brakes), 1, "", "brake events applied"},
};

const fs_model test_cart_model = {
    .name = "testcart",
    .params_size = sizeof(test_cart_params),
    .state_size = sizeof(test_cart_state),
    .command_size = sizeof(test_cart_command),
    .obs_size = sizeof(test_cart_obs),
    .params_default = params_default,
    .params_set = params_set,
    .params_finalize = params_finalize,
    .state_init = state_init,
    .command_neutral = command_neutral,
    .hold = hold,
    .step = step,
    .observe = observe,
    .command_fields = cmd_fields,
    .n_command_fields = sizeof cmd_fields / sizeof cmd_fields[0],
    .obs_fields = obs_fields,
    .n_obs_fields = sizeof obs_fields / sizeof obs_fields[0],
};
