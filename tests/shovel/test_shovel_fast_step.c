/* The step's fast paths against its reference code (reference_step = 1, docs/models.md S9):
 * the same bits, and anchored_trig (not bit-identical) within its budget. Each configuration is
 * stepped twice side by side, once each way, through a varied session — the autopilot through a
 * dig, the loaded swing and the dump; joystick on all three axes with dipper trips, easy and hard
 * digging and a drive's current limit reduced and restored; speed mode; voltage mode with a NaN
 * sample; the autopilot again — and the two whole states are compared with memcmp after every step.
 * The configurations cover the options the fast paths specialise on: coupling, transmission, handle
 * CM, payload model, dig angle and friction, impacts (Hertz included), structural mode and
 * measurement noise, motor sets, integrator and body. */
#include "shovel_test_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shovel/shovel.h"
#include "shovel/shovel_params.h"
#include "shovel/shovel_step.h"

typedef struct {
    const char *name;
    const char *const sets[8][2]; /* key, value; NULL-terminated */
} config;

static const config CONFIGS[] = {
    {"default", {{NULL, NULL}}},
    {"modes, noise, Hertz impacts",
     {{"structural", "1"}, {"noise", "1"}, {"impact", "hertz"}, {"seed", "7"}, {NULL, NULL}}},
    {"thesis variant (gear, explicit coupling, moving CM, payload as force)",
     {{"variant", "thesis"}, {"hoist.i_max", "1e5"}, {NULL, NULL}}},
    {"explicit coupling, moving CM, impact add, thesis dig angle and friction",
     {{"coupling", "explicit"},
      {"handle_cm", "moving"},
      {"impact", "add"},
      {"thesis_dig_angle", "1"},
      {"thesis_friction", "1"},
      {NULL, NULL}}},
    {"analytical motors, payload as force, impact off",
     {{"motor_set", "analytical"}, {"payload_as_force", "1"}, {"impact", "off"}, {NULL, NULL}}},
    {"empirical motors, thesis gains",
     {{"motor_set", "empirical"}, {"thesis_gains", "1"}, {NULL, NULL}}},
    {"full integrator", {{"integrator", "full"}, {NULL, NULL}}},
    {"generic chain body", {{"body", "chain"}, {"noise", "1"}, {NULL, NULL}}},
};

/* reference: 1 the reference step, 0 the fast paths; anchored: anchored_trig (the one fast
 * path that is not bit-identical, checked against its budget below). */
static void make_params(const config *cf, int reference, int anchored, fs_shovel_params *p)
{
    char err[200];
    fs_shovel_params_default(p);
    for (int k = 0; k < 8 && cf->sets[k][0]; k++) {
        const char *v = cf->sets[k][1];
        char *end;
        double x = strtod(v, &end);
        int numeric = *end == '\0';
        if (fs_shovel_params_set(p, cf->sets[k][0], numeric ? x : 0.0, numeric ? NULL : v, err,
                                 sizeof err))
            fail_msg("%s: %s", cf->name, err);
    }
    p->reference_step = reference;
    p->anchored_trig = anchored;
    if (fs_shovel_params_finalize(p, err, sizeof err))
        fail_msg("%s: finalize: %s", cf->name, err);
}

/* The command at step n of the session (dt = 1 ms); may change faults in both states. */
static void session_command(long n, fs_shovel_command *c, fs_shovel_state *s[2],
                            const fs_shovel_params *p)
{
    const double t = (double)n * 1e-3;
    const fs_model *M = &fs_shovel_model;
    if (t < 14.0) {
        c->mode = FS_SH_CMD_AUTOPILOT;
    } else if (t < 26.0) {
        c->mode = FS_SH_CMD_JOYSTICK;
        c->axis[0] = sin(0.9 * t);
        c->axis[1] = sin(1.7 * t + 1.0);
        c->axis[2] = sin(1.3 * t + 2.0);
        c->trip = (uint32_t)(n / 3000);
        c->digging = (n / 5000) % 2 ? FS_SH_HARD : FS_SH_EASY;
        if (n == 16000 || n == 22000) {
            fs_fault f = {.kind = FS_SH_FAULT_CURRENT, .target = 1, .value = 0.4};
            f.clear = n == 22000;
            for (int k = 0; k < 2; k++)
                M->fault(p, s[k], &f);
        }
    } else if (t < 29.0) {
        c->mode = FS_SH_CMD_SPEED;
        for (int j = 0; j < 3; j++)
            c->direct[j] = 0.8 * p->motor[j].w_rated * sin(2.0 * t + j);
    } else if (t < 31.0) {
        c->mode = FS_SH_CMD_VOLTAGE;
        for (int j = 0; j < 3; j++)
            c->direct[j] = 300.0 * sin(3.0 * t + j);
        if (n == 30000)
            c->direct[1] = NAN;
    } else {
        c->mode = FS_SH_CMD_AUTOPILOT;
        memset(c->direct, 0, sizeof c->direct);
    }
}

static void test_fast_step_bit_identical(void **st)
{
    (void)st;
    static fs_shovel_params pf, pr;
    static fs_shovel_state sf, sr;
    const long steps = 40000;
    for (size_t k = 0; k < sizeof CONFIGS / sizeof CONFIGS[0]; k++) {
        const config *cf = &CONFIGS[k];
        make_params(cf, 0, 0, &pf);
        make_params(cf, 1, 0, &pr);
        fs_shovel_state_init(&pf, &sf);
        fs_shovel_state_init(&pr, &sr);
        fs_shovel_command c;
        fs_shovel_command_neutral(&pf, &c);
        fs_shovel_state *both[2] = {&sf, &sr};
        double max_fill = 0, max_impact = 0;
        int hit_limit = 0;
        for (long n = 0; n < steps; n++) {
            session_command(n, &c, both, &pf);
            fs_shovel_step(&pf, &sf, &c, 1e-3);
            fs_shovel_step(&pr, &sr, &c, 1e-3);
            if (memcmp(&sf, &sr, sizeof sf) != 0)
                fail_msg("%s: states differ after step %ld (t = %.3f s)", cf->name, n + 1, sr.t);
            max_fill = fmax(max_fill, sr.lambda);
            max_impact = fmax(max_impact, sr.impact_F);
            hit_limit |=
                sr.faults.current_mask && fabs(sr.ia[1]) >= 0.4 * pr.motor[1].i_max * (1.0 - 1e-12);
        }
        /* The session did what it is for: a dig, and the reduced limit reached. */
        print_message("%s: max fill %.2f, %u digs, largest impact %.0f N, reduced limit %s\n",
                      cf->name, max_fill, sr.n_digs, max_impact, hit_limit ? "reached" : "-");
        if (k == 0) {
            assert_true(max_fill > 0.3 && sr.n_digs >= 1);
            assert_true(hit_limit);
        }
        if (k == 1)
            assert_true(max_impact > 0.0);
    }
}

/* anchored_trig (the default) against libm's trigonometry at every pose (the reference step)
 * through the same session. Budget: joints within 1e-9 rad and 1e-9 m, armature currents
 * within 1e-6 A, the same dig phases at every step, payload to 1e-9 (docs/models.md S9). The
 * configurations with Hertz impacts or measurement noise are left out here: a random draw
 * gated by a threshold may fall on the other side after a round-off difference, which is
 * not what a budget on the dynamics is about (they are bit-identical above with libm's). */
static void test_anchored_trig_within_budget(void **st)
{
    (void)st;
    static fs_shovel_params pf, pr;
    static fs_shovel_state sf, sr;
    const size_t pick[] = {0, 2, 3, 4, 6};
    for (size_t i = 0; i < sizeof pick / sizeof pick[0]; i++) {
        const config *cf = &CONFIGS[pick[i]];
        make_params(cf, 0, 1, &pf);
        make_params(cf, 1, 0, &pr);
        fs_shovel_state_init(&pf, &sf);
        fs_shovel_state_init(&pr, &sr);
        fs_shovel_command c;
        fs_shovel_command_neutral(&pf, &c);
        fs_shovel_state *both[2] = {&sf, &sr};
        double wq = 0, wi = 0;
        int differs = 0;
        for (long n = 0; n < 40000; n++) {
            session_command(n, &c, both, &pf);
            fs_shovel_step(&pf, &sf, &c, 1e-3);
            fs_shovel_step(&pr, &sr, &c, 1e-3);
            for (int k = 0; k < 3; k++) {
                wq = fmax(wq, fabs(sf.q[k] - sr.q[k]));
                wi = fmax(wi, fabs(sf.ia[k] - sr.ia[k]));
            }
            differs |= memcmp(&sf, &sr, sizeof sf) != 0;
            assert_int_equal(sf.phase, sr.phase);
            assert_close_rel(sf.payload, sr.payload, 1e-9, 1.0);
        }
        print_message("%s: anchored vs libm trig: joints %.1e, currents %.1e A\n", cf->name, wq,
                      wi);
        assert_true(wq < 1e-9);
        assert_true(wi < 1e-6);
        if (pick[i] == 0)
            assert_true(differs); /* the option is in effect (not the reference's bits) */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fast_step_bit_identical),
        cmocka_unit_test(test_anchored_trig_within_budget),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
