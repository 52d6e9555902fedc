/* The whole shovel model: docs/models.md S11 F1–F4 and S1, the autopilot dig cycle,
 * determinism, energy conservation of the coupled motor + body system,
 * transmission derivatives, both variants, commands and the interface. */
#include "shovel_test_util.h"

#include <string.h>

#include "core/linalg.h"
#include "shovel/shovel.h"
#include "shovel/shovel_body.h"
#include "shovel/shovel_ctrl.h"
#include "shovel/shovel_cycle.h"
#include "shovel/shovel_dig.h"
#include "shovel/shovel_kin.h"
#include "shovel/shovel_step.h"
#include "shovel/shovel_trans.h"

static void test_f1_end_of_dig(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    fs_sh_dig_terms t;
    fs_sh_dig_terms_eval(&p.soil, 9.8, 1.0, 0.939, 0.342, &t);
    assert_close_rel(t.f1, 264184.5, 1e-3, 1);
    assert_close_rel(t.f2, 53372.76, 1e-3, 1);
    assert_close_rel(t.f3, 20227.5, 1e-3, 1);
    assert_close_rel(t.f4, 20227.5, 1e-3, 1);
    assert_close_rel(t.T, 175770, 1e-3, 1);
    assert_close_rel(t.L, 146475, 1e-3, 1);
    assert_close_rel(t.fpx, 33517.9, 1e-3, 1);
    assert_close_rel(t.fpz, 92089.9, 1e-3, 1);
    assert_close_rel(t.Fx5, -713775.16, 1e-3, 1);
    assert_close_rel(t.Fz5, 92089.9, 1e-3, 1);
    /* exact trig: 0.05 % */
    fs_sh_dig_terms_eval(&p.soil, 9.8, 1.0, cos(20 * DEG), sin(20 * DEG), &t);
    assert_close_rel(t.Fx5, -713775.16, 5e-4, 1);
}

static void test_f2_partial(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    fs_sh_dig_terms t;
    fs_sh_dig_terms_eval(&p.soil, 9.8, 0.0, 0.939, 0.342, &t);
    assert_close_rel(t.Fx5, -210811.7, 1e-3, 1);
    assert_close_abs(t.Fz5, 0.0, 1e-9);
    fs_sh_dig_terms_eval(&p.soil, 9.8, 0.5, 0.939, 0.342, &t);
    assert_close_rel(t.Fx5, -371617, 1e-3, 1);
    assert_close_rel(t.Fz5, 46045, 1e-3, 1);
}

static void test_f3_impact_constants(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    double F[2] = {-713775.16, 92089.9};
    fs_sh_impact_const(&p.soil, FS_SH_IMPACT_ADD, 1, 1, F);
    assert_close_abs(F[0], -703975.16, 1e-6);
    assert_close_abs(F[1], 96989.9, 1e-6);
    double G[2] = {-713775.16, 92089.9};
    fs_sh_impact_const(&p.soil, FS_SH_IMPACT_OPPOSE, 1, 1, G);
    assert_close_abs(G[0], -723575.16, 1e-6);
    assert_close_abs(G[1], 87189.9, 1e-6);
}

static void test_f4_hertz(void **st)
{
    (void)st;
    fs_sh_hertz h;
    fs_sh_hertz_eval(49498, 1000, 2.634e10, 1.0, &h);
    assert_close_rel(h.alpha_max, 1.167e-3, 5e-3, 1e-12);
    assert_close_rel(h.F_max, 1.050e6, 5e-3, 1);
    assert_close_rel(h.eta, 1.050e6, 5e-3, 1);
    assert_close_rel(h.duration, 3.4e-3, 1.5e-2, 1e-12);
    /* F_max = η V^(6/5) */
    fs_sh_hertz h2;
    fs_sh_hertz_eval(49498, 1000, 2.634e10, 2.0, &h2);
    assert_close_rel(h2.F_max, h.eta * pow(2.0, 1.2), 1e-12, 1);
    assert_close_rel(fs_sh_hertz_K2(2.79e10, 0.5), 2.63e10, 5e-3, 1);
}

static void test_engagement(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    double a[3] = {1.0, -0.5, 0}, b[3] = {1.0, -1.0, 0}, c[3] = {-0.1, 0.5, 0},
           d[3] = {20, -7.9, 0}, e[3] = {20, -8.1, 0};
    assert_true(fs_sh_in_pile(&p.soil, a));  /* 0.5 m up, surface at 0.78 m */
    assert_false(fs_sh_in_pile(&p.soil, b)); /* above the 38° face */
    assert_false(fs_sh_in_pile(&p.soil, c)); /* in front of the toe */
    assert_true(fs_sh_in_pile(&p.soil, d));  /* below the 8 m bench */
    assert_false(fs_sh_in_pile(&p.soil, e));
}

/* The bucket force the step applies while digging is thesis Ch. 6, Eq. 6.1–6.46, docs/models.md S6
 * resultant at the current fill: recommended (φ = θ3 + 45°, friction and impacts opposing the
 * motion, payload as a mass) and thesis-literal (φ = 20°, resistance along −x5,
 * payload force fp, impacts added). */
static void test_dig_force_assembly(void **st)
{
    (void)st;
    for (int thesis = 0; thesis < 2; thesis++) {
        fs_shovel_params p;
        fs_shovel_params_default(&p);
        p.soil.noise_easy = 0.0;
        if (thesis) {
            p.thesis_dig_angle = 1, p.thesis_friction = 1, p.payload_as_force = 1;
            p.impact = FS_SH_IMPACT_ADD;
        }
        sh_finalize(&p);
        static fs_shovel_state s;
        fs_shovel_state_init(&p, &s);
        double p6[3] = {2.0, -0.5, 0.0}, p0[3], q[3];
        fs_sh_from_site(&p, p6, p0);
        assert_int_equal(fs_sh_ik(&p, p0, q), 0);
        memcpy(s.q, q, sizeof q);
        s.qd[0] = 0.0, s.qd[1] = 0.08, s.qd[2] = -0.05;
        s.phase = FS_SH_PHASE_DIG, s.lambda = 0.5, s.payload = 5000;
        memcpy(s.dig_start, p6, sizeof p6);
        s.s_offset = 0.5 * p.soil.D;
        fs_shovel_command c;
        fs_shovel_command_neutral(&p, &c);
        fs_shovel_step(&p, &s, &c, 1e-3);
        assert_int_equal(s.phase, FS_SH_PHASE_DIG);
        assert_close_abs(s.lambda, 0.5, 1e-12);
        /* independent assembly from the documented formulas (thesis Ch. 6) */
        double j[9], r[9], v0[3], v5[3];
        fs_sh_jacobian(&p, q, j);
        fs_sh_rot05(q, r);
        double qd0[3] = {0.0, 0.08, -0.05};
        fs_m3_mulv(v0, j, qd0);
        fs_m3_tmulv(v5, r, v0);
        double phi = thesis ? 20 * DEG : q[1] + 45 * DEG;
        fs_sh_dig_terms t;
        fs_sh_dig_terms_eval(&p.soil, p.g, 0.5, cos(phi), sin(phi), &t);
        double resist = t.f1 + t.f2 + t.f3 + t.f4 + t.T + t.L, fx, fz;
        if (thesis) {
            fx = -resist - t.fpx + p.soil.FI;
            fz = t.fpz + p.soil.FII;
        } else {
            double sx = tanh(v5[0] / 0.01), sz = tanh(v5[2] / 0.01);
            fx = -(resist + p.soil.FI) * sx;
            fz = -p.soil.FII * sz;
        }
        assert_close_rel(s.F5[0], fx, 1e-12, 1);
        assert_close_rel(s.F5[1], fz, 1e-12, 1);
        assert_true(v5[0] > 0.05); /* the pose really is hoisting through the cut */
    }
}

/* docs/models.md S4: the thesis's explicit coupling is unstable without the low-pass on
 * q̈ (reflected inertias exceed the motor inertias), stable with 50 ms. */
static void test_explicit_coupling_needs_filter(void **st)
{
    (void)st;
    for (int filt = 0; filt < 2; filt++) {
        char err[200];
        fs_shovel_params p;
        fs_shovel_params_default(&p);
        fs_shovel_params_set(&p, "motor_set", 0, "analytical", err, sizeof err);
        fs_shovel_params_set(&p, "variant", 0, "thesis", err, sizeof err);
        for (int j = 0; j < 3; j++)
            p.motor[j].i_max = 1e5, p.motor[j].v_max = 1e5;
        p.accel_filter_tau = filt ? 0.05 : 1e-4;
        sh_finalize(&p);
        static fs_shovel_state s;
        fs_shovel_state_init(&p, &s);
        fs_shovel_command c;
        fs_shovel_command_neutral(&p, &c);
        c.axis[0] = 0.5, c.axis[2] = 0.3;
        double wmax = 0;
        for (int n = 0; n < 3000 && isfinite(wmax); n++) {
            fs_shovel_step(&p, &s, &c, 1e-3);
            wmax = fmax(wmax, fabs(s.wm[2]));
        }
        if (filt)
            assert_true(wmax < 2.0 * p.motor[2].w_rated);
        else
            assert_true(!isfinite(wmax) || wmax > 1e6);
    }
}

/* G and Ġω of the rope/pinion map against finite differences of the rope
 * length along the motion. */
static void test_transmission(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    double q[3] = {0.1, -25 * DEG, 6}, wm[3] = {30, 50, -40}, G[9], qd[3], gdw[3];
    fs_sh_trans_map(&p, q, wm, G, qd, gdw);
    /* ℓ̇ = −R_h r2 ω_h and ḋ4 = R_c r3 ω_c must hold along q̇ */
    double lt, ld, l = fs_sh_rope_length(&p, q[1], q[2], &lt, &ld);
    assert_close_rel(lt * qd[1] + ld * qd[2], -p.R_h * p.motor[1].r * wm[1], 1e-12, 1e-9);
    assert_close_rel(qd[2], p.R_c * p.motor[2].r * wm[2], 1e-12, 1e-9);
    /* docs/models.md S4 example: ℓ = 12.722 m at (0, −25°, 6) */
    assert_close_rel(l, 12.722, 1e-3, 1);
    /* Ġω: the θ3 acceleration at constant motor speeds, by central differences */
    const double h = 1e-5;
    double qp[3], qm[3], Gp[9], Gm[9], qdp[3], qdm[3], t3[3];
    for (int k = 0; k < 3; k++)
        qp[k] = q[k] + h * qd[k], qm[k] = q[k] - h * qd[k];
    fs_sh_trans_map(&p, qp, wm, Gp, qdp, t3);
    fs_sh_trans_map(&p, qm, wm, Gm, qdm, t3);
    for (int k = 0; k < 3; k++)
        assert_close_abs(gdw[k], (qdp[k] - qdm[k]) / (2 * h), 1e-6);
}

static void run(const fs_shovel_params *p, fs_shovel_state *s, const fs_shovel_command *c, double T)
{
    int n = (int)(T / 1e-3 + 0.5);
    for (int i = 0; i < n; i++)
        fs_shovel_step(p, s, c, 1e-3);
}

/* S1: rated swing reference with set C gives θ̇1 = r1 · 108.85 rad/s. */
static void test_s1_swing_rate(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    c.axis[0] = 1.0;
    run(&p, &s, &c, 8.0);
    assert_close_rel(s.qd[0], 108.85 / 382.3692, 2e-2, 1e-9);
    assert_close_rel(s.qd[0], 0.2847, 2e-2, 1e-9);
    assert_true(fabs(s.v[0]) < p.motor[0].v_max); /* reached within the supply */
    /* a 90° swing from rest takes about 5.5 s plus acceleration */
    fs_shovel_state_init(&p, &s);
    double t = 0;
    while (s.q[0] < M_PI / 2 && t < 20) {
        fs_shovel_step(&p, &s, &c, 1e-3);
        t += 1e-3;
    }
    assert_true(t > 5.5 && t < 9.0);
}

/* The autopilot fills the bucket, dumps it, and the drives stay within
 * their voltage and current limits; a second cycle starts. */
static void test_autopilot_cycle(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    c.mode = FS_SH_CMD_AUTOPILOT;
    double max_pay = 0, imax[3] = {0}, vmax[3] = {0};
    int dumped = 0;
    for (int n = 0; n < 70000 && s.ap_cycles < 1; n++) {
        fs_shovel_step(&p, &s, &c, 1e-3);
        if (s.payload > max_pay)
            max_pay = s.payload;
        if (max_pay >= p.soil.Mp && s.payload == 0.0)
            dumped = 1;
        for (int j = 0; j < 3; j++) {
            imax[j] = fmax(imax[j], fabs(s.ia[j]));
            vmax[j] = fmax(vmax[j], fabs(s.v[j]));
        }
        assert_true(isfinite(s.q[0]) && isfinite(s.q[1]) && isfinite(s.q[2]));
    }
    assert_int_equal(s.ap_cycles, 1);
    assert_close_rel(max_pay, p.soil.Mp, 1e-9, 1); /* full bucket */
    assert_true(dumped);
    assert_true(s.n_digs >= 1);
    for (int j = 0; j < 3; j++) {
        assert_true(imax[j] <= p.motor[j].i_max * (1 + 1e-12));
        assert_true(vmax[j] <= p.motor[j].v_max * (1 + 1e-12));
    }
    /* swing and crowd never needed their current limit */
    assert_true(imax[2] < p.motor[2].i_max);
    assert_true(s.t < 70.0);
}

/* The autopilot's steady cycle (shovel_cycle.h): every cycle fills and dumps
 * the full bucket, the drives stay within their current limits (the swing and
 * crowd reach theirs for less than 5 % of the cycle), the net armature
 * energy is positive and below the motoring part, and the cycle time lies
 * between two bounds reasoned from the cycle's own limits: below, two 90°
 * swings each no faster than the minimum θ/v + v/a of a move at the
 * autopilot's top swing speed v = 0.28 rad/s and its current-limited
 * accelerations a = 0.06 rad/s² (empty) and 0.055 rad/s² (loaded), plus
 * the 5 m fill length at the 0.5 m/s dig speed; above, that plus 15 s for
 * what the overlaps leave (the dig's ramps, the approach step, the exit
 * through the pile). The previous cycle (46.2 s: a one-second dump before
 * the swing back, 0.05 rad/s² swings, a 0.5 m approach) is above that
 * bound, as the old sequential one (≈ 52 s) was. */
static void test_autopilot_cycle_figures(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    fs_sh_cycle cy[3];
    assert_int_equal(fs_sh_cycle_measure(&p, &s, 1e-3, 240.0, cy, 3), 3);
    const double v = 0.28, th = M_PI / 2;
    const double lower = (th / v + v / 0.06) + (th / v + v / 0.055) + p.soil.D / 0.5;
    for (int k = 0; k < 3; k++) {
        const fs_sh_cycle *y = &cy[k];
        printf("cycle %d: %.2f s, payload %.0f kg, energy %.2f MJ net / %.2f MJ motoring, "
               "bounds %.1f..%.1f s\n",
               k + 1, y->duration, y->payload, y->energy_net / 1e6, y->energy_motoring / 1e6, lower,
               lower + 15.0);
        assert_true(y->dumped);
        assert_close_rel(y->payload, p.soil.Mp, 1e-9, 1);
        for (int j = 0; j < 3; j++)
            assert_true(y->i_peak[j] <= p.motor[j].i_max * (1 + 1e-12));
        assert_true(y->t_at_limit[0] < 0.05 * y->duration);
        assert_true(y->t_at_limit[2] < 0.05 * y->duration);
        assert_true(y->energy_net > 0 && y->energy_net < y->energy_motoring);
        if (k > 0) { /* the first starts at the face, without the swing back */
            assert_true(y->duration > lower);
            assert_true(y->duration < lower + 15.0);
        }
    }
}

/* Two runs with the same seed and inputs are bit-identical (noise, Hertz
 * impacts and structural modes on); a different seed differs. */
static void test_determinism(void **st)
{
    (void)st;
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    p.noise = 1, p.structural = 1, p.impact = FS_SH_IMPACT_HERTZ, p.seed = 42;
    sh_finalize(&p);
    static fs_shovel_state a, b;
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    c.mode = FS_SH_CMD_AUTOPILOT;
    c.digging = FS_SH_HARD;
    fs_shovel_state_init(&p, &a);
    fs_shovel_state_init(&p, &b);
    run(&p, &a, &c, 20.0);
    run(&p, &b, &c, 20.0);
    assert_memory_equal(&a, &b, sizeof a);
    p.seed = 43;
    sh_finalize(&p);
    fs_shovel_state_init(&p, &b);
    run(&p, &b, &c, 20.0);
    assert_true(memcmp(&a, &b, sizeof a) != 0);
}

/* Coupled motors + rope + body conserve kinetic energy with damping,
 * gravity and inputs off (k2 = 0 and v = 0 keep the currents at zero). */
static void test_energy_coupled(void **st)
{
    (void)st;
    for (int variant = 0; variant < 2; variant++) {
        fs_shovel_params p;
        fs_shovel_params_default(&p);
        p.g = 0.0;
        p.integrator = FS_SH_INTEGRATOR_FULL; /* RK4 over the whole coupled system */
        if (variant)
            p.transmission = FS_SH_GEAR_ONLY;
        for (int j = 0; j < 3; j++)
            p.motor[j].b = 0.0, p.motor[j].k2 = 0.0;
        sh_finalize(&p);
        static fs_shovel_state s;
        fs_shovel_state_init(&p, &s);
        memset(s.ia, 0, sizeof s.ia);
        /* speeds that keep θ3 and d4 off their end stops for 10 s */
        s.wm[0] = 20, s.wm[1] = variant ? 3 : 15, s.wm[2] = variant ? -5 : -10;
        fs_shovel_command c;
        fs_shovel_command_neutral(&p, &c);
        c.mode = FS_SH_CMD_VOLTAGE;
        double G[9], gdw[3];
        fs_sh_trans_map(&p, s.q, s.wm, G, s.qd, gdw);
        double e0 = fs_sh_kinetic_energy(&p, s.q, s.qd, 0), emax = 0;
        for (int j = 0; j < 3; j++)
            e0 += 0.5 * p.motor[j].J * s.wm[j] * s.wm[j];
        for (int n = 0; n < 10000; n++) {
            fs_shovel_step(&p, &s, &c, 1e-3);
            double e = fs_sh_kinetic_energy(&p, s.q, s.qd, 0);
            for (int j = 0; j < 3; j++)
                e += 0.5 * p.motor[j].J * s.wm[j] * s.wm[j];
            emax = fmax(emax, fabs(e - e0) / e0);
        }
        assert_true(s.q[2] > p.d4_min && s.q[2] < p.d4_max); /* no end stop touched */
        assert_true(emax < 1e-6);
    }
}

/* The default integrator holds the rigid-body terms over a step (at the
 * predicted mid-step pose); it must agree with RK4 over the whole coupled
 * system through a dig: bucket path within 5 mm, payload within 1 %. */
static void test_held_matches_full(void **st)
{
    (void)st;
    fs_shovel_params a, b;
    sh_params(&a);
    fs_shovel_params_default(&b);
    b.integrator = FS_SH_INTEGRATOR_FULL;
    sh_finalize(&b);
    static fs_shovel_state sa, sb;
    fs_shovel_state_init(&a, &sa);
    fs_shovel_state_init(&b, &sb);
    fs_shovel_command c;
    fs_shovel_command_neutral(&a, &c);
    c.mode = FS_SH_CMD_AUTOPILOT;
    double worst = 0;
    for (int n = 0; n < 22000; n++) {
        fs_shovel_step(&a, &sa, &c, 1e-3);
        fs_shovel_step(&b, &sb, &c, 1e-3);
        double pa[3], pb[3];
        fs_sh_fk(&a, sa.q, pa);
        fs_sh_fk(&b, sb.q, pb);
        double d = hypot(hypot(pa[0] - pb[0], pa[1] - pb[1]), pa[2] - pb[2]);
        worst = fmax(worst, d);
    }
    assert_true(sb.lambda > 0.5); /* the comparison went through a dig */
    assert_true(worst < 5e-3);
    assert_close_rel(sa.payload, sb.payload, 1e-2, 1);
}

/* Held-term energy drift with gravity, damping and inputs off stays small. */
static void test_energy_held(void **st)
{
    (void)st;
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    p.g = 0.0;
    for (int j = 0; j < 3; j++)
        p.motor[j].b = 0.0, p.motor[j].k2 = 0.0;
    sh_finalize(&p);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    memset(s.ia, 0, sizeof s.ia);
    s.wm[0] = 20, s.wm[1] = 15, s.wm[2] = -10;
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    c.mode = FS_SH_CMD_VOLTAGE;
    double G[9], gdw[3];
    fs_sh_trans_map(&p, s.q, s.wm, G, s.qd, gdw);
    double e0 = fs_sh_kinetic_energy(&p, s.q, s.qd, 0), e = 0;
    for (int j = 0; j < 3; j++)
        e0 += 0.5 * p.motor[j].J * s.wm[j] * s.wm[j];
    run(&p, &s, &c, 10.0);
    e = fs_sh_kinetic_energy(&p, s.q, s.qd, 0);
    for (int j = 0; j < 3; j++)
        e += 0.5 * p.motor[j].J * s.wm[j] * s.wm[j];
    assert_true(fabs(e - e0) / e0 < 1e-3);
}

/* The thesis-literal variant (gear-only mapping, explicit coupling, moving
 * CM, analytical motors with printed gains) runs and holds still. */
static void test_thesis_variant_runs(void **st)
{
    (void)st;
    char err[200];
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    assert_int_equal(fs_shovel_params_set(&p, "motor_set", 0, "analytical", err, sizeof err), 0);
    assert_int_equal(fs_shovel_params_set(&p, "variant", 0, "thesis", err, sizeof err), 0);
    /* the gear-only hoist cannot hold the dipper within 3.5 kA (thesis Ch. 4, docs/models.md S4):
     * lift the limits to observe the thesis's own loop */
    for (int j = 0; j < 3; j++)
        p.motor[j].i_max = 1e5, p.motor[j].v_max = 1e5;
    sh_finalize(&p);
    assert_int_equal(p.transmission, FS_SH_GEAR_ONLY);
    assert_true(p.thesis_gains);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    double q0[3] = {s.q[0], s.q[1], s.q[2]};
    run(&p, &s, &c, 3.0);
    for (int k = 0; k < 3; k++)
        assert_close_abs(s.q[k], q0[k], 1e-3);
    /* and follows a hoist reference */
    c.axis[1] = 0.5;
    run(&p, &s, &c,
        0.6); /* θ̇3 = r2 ω_h ≈ 0.78 rad/s: the limit is near (thesis Ch. 4, docs/models.md S4) */
    assert_true(s.qd[1] > 0);
    assert_close_rel(s.wm[1], (0.5 - 0.05) / 0.95 * 78.5, 5e-2, 1e-9);
}

static void test_joystick_and_trip(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    /* inside the dead band nothing moves */
    c.axis[0] = 0.04, c.axis[1] = -0.04, c.axis[2] = 0.049;
    fs_shovel_step(&p, &s, &c, 1e-3);
    for (int j = 0; j < 3; j++)
        assert_close_abs(s.wref[j], 0.0, 1e-12);
    /* full stick: the reference ramps at full scale per 0.5 s */
    c.axis[0] = 1.0;
    run(&p, &s, &c, 0.25);
    assert_close_rel(s.wref[0], 0.5 * 108.85, 1e-2, 1);
    run(&p, &s, &c, 0.5);
    assert_close_rel(s.wref[0], 108.85, 1e-12, 1);
    /* trip counter: a new value dumps a loaded bucket once */
    s.payload = 5000, s.lambda = 0.5, s.phase = FS_SH_PHASE_LOADED;
    c.axis[0] = 0;
    c.trip = 7;
    fs_shovel_step(&p, &s, &c, 1e-3);
    assert_int_equal(s.phase, FS_SH_PHASE_DUMP);
    run(&p, &s, &c, 1.1);
    assert_close_abs(s.payload, 0.0, 1e-12);
    assert_int_equal(s.phase, FS_SH_PHASE_EMPTY);
    /* the same counter value again does nothing */
    s.payload = 5000, s.phase = FS_SH_PHASE_LOADED;
    fs_shovel_step(&p, &s, &c, 1e-3);
    assert_int_equal(s.phase, FS_SH_PHASE_LOADED);
}

/* Holding a stick against a limit: the software limit stops the reference
 * and the end stops keep θ3 and d4 at their limits. */
static void test_joint_limits(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    static fs_shovel_state s;
    fs_shovel_command c;
    for (int dir = -1; dir <= 1; dir += 2) {
        fs_shovel_state_init(&p, &s);
        fs_shovel_command_neutral(&p, &c);
        c.axis[1] = dir, c.axis[2] = dir;
        double lo3 = 1e9, hi3 = -1e9, lo4 = 1e9, hi4 = -1e9;
        for (int n = 0; n < 30000; n++) {
            fs_shovel_step(&p, &s, &c, 1e-3);
            lo3 = fmin(lo3, s.q[1]), hi3 = fmax(hi3, s.q[1]);
            lo4 = fmin(lo4, s.q[2]), hi4 = fmax(hi4, s.q[2]);
        }
        /* a full-speed arrival overshoots into the stop by ≈ 1.5° at most */
        assert_true(lo3 > p.th3_min - 0.03 && hi3 < p.th3_max + 0.03);
        assert_true(lo4 > p.d4_min - 0.05 && hi4 < p.d4_max + 0.05);
        /* and it got there: θ3 both ways; d4 outward. (Inward the rope,
         * a bilateral constraint in this model, holds the handle once θ3 sits
         * on its lower stop: a real rope would go slack, docs/models.md.) */
        assert_true(dir > 0 ? hi3 > p.th3_max - 0.01 : lo3 < p.th3_min + 0.01);
        if (dir > 0)
            assert_true(hi4 > p.d4_max - 0.01);
    }
}

/* Lowering the bucket onto the pit floor in front of the toe: the floor
 * carries it (a few cm of penalty penetration), even with the hoist paying
 * out rope. */
static void test_pit_floor(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    c.axis[1] = -0.5, c.axis[2] = -0.2;
    run(&p, &s, &c, 3.0);
    c.axis[0] = -1.0, c.axis[1] = -0.3, c.axis[2] = 0.4; /* swing away from the face */
    double deepest = -1e9;
    for (int n = 0; n < 9000; n++) {
        fs_shovel_step(&p, &s, &c, 1e-3);
        double p0[3], p6[3];
        fs_sh_fk(&p, s.q, p0);
        fs_sh_to_site(&p, p0, p6);
        if (p6[0] < 0)
            deepest = fmax(deepest, p6[1]); /* y6 > 0: below the floor */
    }
    assert_true(deepest > 0.0);  /* it did reach the floor */
    assert_true(deepest < 0.25); /* and the floor held it */
    assert_true(s.F5[1] < 0.0);  /* pushing the bucket up (−z5 points up here) */
}

static void test_direct_modes(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    static fs_shovel_state s;
    fs_shovel_state_init(&p, &s);
    fs_shovel_command c;
    fs_shovel_command_neutral(&p, &c);
    c.mode = FS_SH_CMD_SPEED;
    c.direct[2] = 20.0; /* crowd out */
    run(&p, &s, &c, 1.0);
    assert_close_rel(s.wm[2], 20.0, 2e-2, 1);
    assert_close_rel(s.qd[2], 20.0 * p.R_c * p.motor[2].r, 2e-2, 1e-9);
    c.mode = FS_SH_CMD_VOLTAGE;
    c.direct[0] = 5000, c.direct[1] = 0, c.direct[2] = 0; /* clamped to 600 V */
    fs_shovel_step(&p, &s, &c, 1e-3);
    assert_close_abs(s.v[0], 600.0, 1e-9);
    /* non-finite command values count as neutral in every mode */
    for (uint32_t mode = 0; mode < 3; mode++) {
        c.mode = mode;
        c.axis[0] = NAN, c.axis[1] = INFINITY, c.axis[2] = -INFINITY;
        c.direct[0] = NAN, c.direct[1] = INFINITY, c.direct[2] = NAN;
        run(&p, &s, &c, 0.1);
        for (int k = 0; k < 3; k++)
            assert_true(isfinite(s.q[k]) && isfinite(s.wm[k]) && isfinite(s.ia[k]));
    }
}

/* Gains from the parameter set: pole placement on set C puts every loop on
 * the ITAE polynomial; the empirical set with the thesis's 1/Ia disturbance
 * gain reproduces the printed feed-forward c_d (thesis Sec. 9.2, docs/models.md S7). */
static void test_gains_from_params(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    for (int j = 0; j < 3; j++) {
        double coef[5], c[3];
        fs_sh_motor_coef(&p.motor[j], coef);
        fs_sh_char_poly(coef, p.motor[j].k_w, p.motor[j].k_i, p.motor[j].k_I, c);
        assert_close_rel(c[2], 87.5, 1e-12, 1);
        assert_close_rel(c[1], 5374.5, 1e-12, 1);
        assert_close_rel(c[0], 124969.0, 1e-12, 1);
    }
    char err[200];
    fs_shovel_params_default(&p);
    assert_int_equal(fs_shovel_params_set(&p, "motor_set", 0, "empirical", err, sizeof err), 0);
    p.thesis_td_gain = 1;
    sh_finalize(&p);
    const double cd[3] = {0.0937, 0.0294, 0.039};
    for (int j = 0; j < 3; j++)
        assert_close_rel(p.motor[j].c_d, cd[j], j == 2 ? 1e-2 : 5e-3, 1e-9);
}

static void test_params_errors(void **st)
{
    (void)st;
    char err[200];
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    assert_int_equal(fs_shovel_params_set(&p, "nonsense", 1, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "nonsense"));
    assert_int_equal(fs_shovel_params_set(&p, "motor_set", 0, "bogus", err, sizeof err), -1);
    assert_int_equal(fs_shovel_params_set(&p, "noise", 2, NULL, err, sizeof err), -1);
    assert_int_equal(fs_shovel_params_set(&p, "hoist.Ra", 0.1, NULL, err, sizeof err), 0);
    assert_close_abs(p.motor[1].Ra, 0.1, 0);
    assert_int_equal(fs_shovel_params_set(&p, "soil.mu", 0.4, NULL, err, sizeof err), 0);
    assert_close_abs(p.soil.mu, 0.4, 0);
    assert_int_equal(fs_shovel_params_set(&p, "d4_max", 0.5, NULL, err, sizeof err), 0);
    assert_int_equal(fs_shovel_params_finalize(&p, err, sizeof err), -1);
    assert_non_null(strstr(err, "d4"));
    fs_shovel_params_default(&p);
    assert_int_equal(fs_shovel_params_set(&p, "thesis_gains", 1, NULL, err, sizeof err), 0);
    assert_int_equal(fs_shovel_params_finalize(&p, err, sizeof err), -1);
    /* "variant" then "motor_set" in either order gives the same thesis set */
    fs_shovel_params q1, q2;
    fs_shovel_params_default(&q1);
    fs_shovel_params_default(&q2);
    assert_int_equal(fs_shovel_params_set(&q1, "variant", 0, "thesis", err, sizeof err), 0);
    assert_int_equal(fs_shovel_params_set(&q1, "motor_set", 0, "empirical", err, sizeof err), 0);
    assert_int_equal(fs_shovel_params_set(&q2, "motor_set", 0, "empirical", err, sizeof err), 0);
    assert_int_equal(fs_shovel_params_set(&q2, "variant", 0, "thesis", err, sizeof err), 0);
    assert_int_equal(q1.thesis_gains, 1);
    assert_int_equal(q1.thesis_td_gain, 1);
    assert_int_equal(q2.thesis_gains, 1);
    assert_int_equal(q2.thesis_td_gain, 1);
    fs_shovel_params_default(&p);
    p.motor[2].La = -1;
    assert_int_equal(fs_shovel_params_finalize(&p, err, sizeof err), -1);
    assert_non_null(strstr(err, "crowd"));
}

static void test_interface(void **st)
{
    (void)st;
    const fs_model *m = &fs_shovel_model;
    assert_string_equal(m->name, "shovel");
    assert_true(m->state_size < 2048);
    char pbuf[sizeof(fs_shovel_params)], err[200];
    m->params_default(pbuf);
    assert_int_equal(m->params_finalize(pbuf, err, sizeof err), 0);
    /* field tables cover their structs and are in range */
    for (unsigned i = 0; i < m->n_obs_fields; i++) {
        const fs_field *f = &m->obs_fields[i];
        assert_true(f->offset + f->count * 8 <= m->obs_size);
        assert_non_null(f->doc);
    }
    for (unsigned i = 0; i < m->n_command_fields; i++) {
        const fs_field *f = &m->command_fields[i];
        assert_true(f->offset + f->count * (f->type == FS_FIELD_F64 ? 8 : 4) <= m->command_size);
    }
    static fs_shovel_state s;
    fs_shovel_obs o;
    fs_shovel_command c;
    m->state_init(pbuf, &s);
    m->command_neutral(pbuf, &c);
    m->step(pbuf, &s, &c, 1e-3);
    m->observe(pbuf, &s, &o);
    /* the observation agrees with forward kinematics and the drawing points */
    double p0[3];
    fs_sh_fk((fs_shovel_params *)pbuf, s.q, p0);
    for (int k = 0; k < 3; k++)
        assert_close_abs(o.bucket0[k], p0[k], 1e-12);
    double d[3] = {o.bucket0[0] - o.sheave0[0], 0, o.bucket0[2] - o.sheave0[2]};
    assert_close_rel(sqrt(d[0] * d[0] + d[2] * d[2]), o.rope_length, 1e-9, 1);
    /* at rest: neutral command holds the machine */
    run((const fs_shovel_params *)pbuf, &s, &c, 2.0);
    assert_close_abs(s.q[1], 0.0, 1e-3);
    assert_close_abs(s.q[2], 4.0, 1e-3);
}

/* The closed-form body (the default) against the generic chain (body =
 * chain, the reference) over the whole coupled model: 60 s of the autopilot
 * (a dig, the loaded swing, the dump, the next dig) and 60 s of a joystick
 * session on all three axes with dipper trips. Budget: joints within 1e-9 rad
 * and 1e-9 m, armature currents within 1e-6 A, the same dig phases and
 * payload to 1e-9 (measured: ~3e-15 and ~2e-9 A, round-off). */
static void test_closed_body_matches_chain(void **st)
{
    (void)st;
    static fs_shovel_params a, b;
    sh_params(&a);
    fs_shovel_params_default(&b);
    b.body = FS_SH_BODY_CHAIN;
    sh_finalize(&b);
    assert_int_equal(a.body, FS_SH_BODY_CLOSED);
    for (int session = 0; session < 2; session++) {
        static fs_shovel_state sa, sb;
        fs_shovel_state_init(&a, &sa);
        fs_shovel_state_init(&b, &sb);
        fs_shovel_command c;
        fs_shovel_command_neutral(&a, &c);
        c.mode = session == 0 ? FS_SH_CMD_AUTOPILOT : FS_SH_CMD_JOYSTICK;
        double wq = 0, wi = 0, max_pay = 0;
        for (int n = 0; n < 60000; n++) {
            if (session == 1) {
                const double t = n * 1e-3;
                c.axis[0] = sin(0.3 * t), c.axis[1] = sin(0.7 * t + 1),
                c.axis[2] = sin(0.5 * t + 2);
                c.trip = (uint32_t)(n / 10000);
            }
            fs_shovel_step(&a, &sa, &c, 1e-3);
            fs_shovel_step(&b, &sb, &c, 1e-3);
            for (int k = 0; k < 3; k++) {
                wq = fmax(wq, fabs(sa.q[k] - sb.q[k]));
                wi = fmax(wi, fabs(sa.ia[k] - sb.ia[k]));
            }
            assert_int_equal(sa.phase, sb.phase);
            assert_close_rel(sa.payload, sb.payload, 1e-9, 1.0);
            max_pay = fmax(max_pay, sb.payload);
        }
        if (session == 0)
            assert_true(sb.n_digs >= 1 && max_pay > 0.5 * b.soil.Mp); /* it went through a dig */
        assert_true(wq < 1e-9);
        assert_true(wi < 1e-6);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_f1_end_of_dig),
        cmocka_unit_test(test_f2_partial),
        cmocka_unit_test(test_f3_impact_constants),
        cmocka_unit_test(test_f4_hertz),
        cmocka_unit_test(test_engagement),
        cmocka_unit_test(test_transmission),
        cmocka_unit_test(test_dig_force_assembly),
        cmocka_unit_test(test_explicit_coupling_needs_filter),
        cmocka_unit_test(test_s1_swing_rate),
        cmocka_unit_test(test_autopilot_cycle),
        cmocka_unit_test(test_autopilot_cycle_figures),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_energy_coupled),
        cmocka_unit_test(test_held_matches_full),
        cmocka_unit_test(test_closed_body_matches_chain),
        cmocka_unit_test(test_energy_held),
        cmocka_unit_test(test_thesis_variant_runs),
        cmocka_unit_test(test_joystick_and_trip),
        cmocka_unit_test(test_direct_modes),
        cmocka_unit_test(test_joint_limits),
        cmocka_unit_test(test_pit_floor),
        cmocka_unit_test(test_gains_from_params),
        cmocka_unit_test(test_params_errors),
        cmocka_unit_test(test_interface),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
