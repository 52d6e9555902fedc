/* operator.c — scripted operators (operator.h). */
#include "operator.h"

#include <math.h>
#include <string.h>

#include "forwarder/forwarder.h"
#include "shovel/shovel_types.h"

int fs_operator_parse(const char *name, fs_operator_kind *kind)
{
    if (!strcmp(name, "good"))
        *kind = FS_OPERATOR_GOOD;
    else if (!strcmp(name, "careless"))
        *kind = FS_OPERATOR_CARELESS;
    else
        return -1;
    return 0;
}

void fs_operator_init(fs_operator *op, fs_operator_kind kind, uint64_t seed)
{
    memset(op, 0, sizeof *op);
    op->kind = kind;
    op->rng = seed ? seed : 0x9e3779b97f4a7c15ull;
}

static double uniform(fs_operator *op) /* [-1, 1) */
{
    uint64_t x = op->rng;
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    op->rng = x;
    return (double)(x >> 11) / 4503599627370496.0 - 1.0;
}

static double clamp(double v, double lim)
{
    return v > lim ? lim : v < -lim ? -lim : v;
}

/* Random jerks, changed every 0.7 s. */
static void jerks(fs_operator *op, double t)
{
    if (t >= op->next_change) {
        for (int i = 0; i < 3; i++)
            op->jerk[i] = uniform(op) > 0 ? 1.0 : -1.0;
        op->next_change = t + 0.7;
    }
}

static int forwarder(fs_operator *op, const fs_exercise *ex, double t, const fs_fw_obs *o,
                     unsigned zones_reached, fs_fw_command *c)
{
    const fs_ex_task *tk = &ex->task;
    if (tk->kind == FS_TASK_TARGETS) {
        c->cartesian = 0;
        double err[3] = {0, 0, 0};
        int used[3] = {0, 0, 0};
        for (unsigned i = 0; i < tk->n_targets; i++) {
            const fs_ex_target *g = &tk->targets[i];
            if (g->field.command || strcmp(g->field.field->name, "q") || g->field.index > 2)
                return -1;
            err[g->field.index] = g->value - o->setpoint[g->field.index];
            used[g->field.index] = 1;
        }
        if (op->kind == FS_OPERATOR_CARELESS)
            jerks(op, t);
        for (int i = 0; i < 3; i++) {
            if (op->kind == FS_OPERATOR_GOOD)
                /* a gentle proportional law on the set-point (1.5 /s, at
                 * most a third of the stick) */
                c->axis[i] = used[i] ? clamp(1.5 * err[i], 0.35) : 0.0;
            else /* full deflection towards the target, random jerks elsewhere */
                c->axis[i] = used[i] ? (fabs(err[i]) > 0.01 ? (err[i] > 0 ? 1.0 : -1.0) : 0.0)
                                     : 0.5 * op->jerk[i];
        }
        return 0;
    }
    if (tk->kind == FS_TASK_ZONES) {
        /* Cartesian joystick: the axes command the tip velocity; steer the
         * tip so that the hanging grapple comes to the zone centre. */
        c->cartesian = 1;
        unsigned z = zones_reached < tk->n_zones ? zones_reached : tk->n_zones - 1;
        if (op->kind == FS_OPERATOR_CARELESS)
            jerks(op, t);
        for (int k = 0; k < 3; k++) {
            /* a good operator carries the load above the zone's centre
             * (half its radius higher: still inside it), clear of the ground
             * a centre may lie near */
            double lift = op->kind == FS_OPERATOR_GOOD && k == 2 ? 0.5 * tk->zones[z].radius : 0;
            double e = tk->zones[z].center[k] + lift - o->grapple[k];
            c->axis[k] = op->kind == FS_OPERATOR_GOOD
                             ? clamp(0.8 * e, 0.3)
                             : (e > 0 ? 1.0 : -1.0) * 0.5 + 0.5 * op->jerk[k];
        }
        return 0;
    }
    return -1;
}

static int shovel(fs_operator *op, const fs_exercise *ex, double t, fs_shovel_command *c)
{
    (void)ex;
    if (op->kind == FS_OPERATOR_GOOD) {
        c->mode = FS_SH_CMD_AUTOPILOT;
        return 0;
    }
    /* careless: the joysticks slammed about at random */
    c->mode = FS_SH_CMD_JOYSTICK;
    jerks(op, t);
    for (int i = 0; i < 3; i++)
        c->axis[i] = op->jerk[i];
    return 0;
}

int fs_operator_command(fs_operator *op, const fs_exercise *ex, double t, const void *obs,
                        unsigned zones_reached, void *command)
{
    if (!strcmp(ex->machine, "forwarder"))
        return forwarder(op, ex, t, obs, zones_reached, command);
    if (!strcmp(ex->machine, "shovel"))
        return shovel(op, ex, t, command);
    return -1;
}
