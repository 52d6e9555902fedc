/* test_fw_sim.c — the simulation cases of docs/models.md F7: thesis tables T1–T10,
 * set-point runs R6/R7 (T19/T20), base modes R8, energy R9, open-loop replay
 * R10 (T18). R-values are the numbers printed by an independent numerical reference
 * implementation
 * (tests/forwarder/forwarder_reference.out and docs/models.md F7). */
#include "fs_test.h"

#include "fw_thesis_ground.h"

#include <string.h>

#include "core/integrate.h"
#include "core/linalg.h"
#include "forwarder/forwarder.h"
#include "forwarder/fw_kinematics.h"

#define D2R (M_PI / 180.0)

static fs_fw_params make(fs_fw_variant v, fs_fw_base_mode bm, fs_fw_control c, int limits)
{
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = v, p.base_mode = bm, p.control = c, p.limits = limits;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    return p;
}

/* --- T1–T4: the thesis's parameter derivations reproduce the defaults -- */

static void t1_t3_tires(void **s)
{
    (void)s;
    fs_fw_params p = make(FS_FW_8DOF, FS_FW_BASE_EXACT, FS_FW_CTRL_SETPOINT, 0);
    /* Table 4.2 end-point slope 49.23 kgf/mm (the thesis rounds to 2
     * decimals, then converts with g = 9.81). */
    double slope = (4300.0 - 1100.0) / (90.0 - 25.0);
    assert_close_abs(slope, 49.23, 5e-3);
    double k = round(slope * 100) / 100 * 1000.0 * 9.81;
    assert_close_rel(k, 482946, 1e-5, 1);
    assert_close_rel(p.k_z, 4 * k, 1e-5, 1);
    assert_close_rel(p.k_roll, k * 3.124 * 3.124, 1e-5, 1);
    assert_close_rel(p.k_pitch, k * 3.048 * 3.048, 1e-5, 1);
    /* T2: ζ from the amplitude ratio 1.25, rounded to 0.035 by the thesis. */
    double zeta = log(1.25) / (2 * M_PI);
    assert_close_abs(zeta, 0.0355, 5e-5);
    double b = 2 * 0.035 * sqrt(k * 759.0);
    assert_close_rel(b, 1340, 1e-3, 1);
    assert_close_rel(p.b_z, 4 * b, 1e-3, 1);
    assert_close_rel(p.b_roll, b * 3.124 * 3.124, 1e-3, 1);
    assert_close_rel(p.b_pitch, b * 3.048 * 3.048, 1e-3, 1);
    /* T3: the MODEL's single-tire stiffness (the wheel contact's k_z/4 from
     * its Table 4.3 k_z, not the k computed above) with the thesis's tire
     * mass 759 kg gives Sec. 4.4's natural frequency 25.22 rad/s, and agrees
     * with the drop test's measured 2π/0.25 s within the thesis's 0.4 %. */
    fs_fw_params pw;
    fs_fw_params_default(&pw);
    char err[128];
    assert_int_equal(fs_fw_params_finalize(&pw, err, sizeof err), 0);
    assert_close_rel(sqrt(pw.wheel_k / 759.0), 25.22, 5e-4, 1);
    assert_close_rel(sqrt(pw.wheel_k / 759.0), 2 * M_PI / 0.25, 5e-3, 1);
}

/* T4: the thesis's pendulum relation (Eq. 4.1–4.3, ω = 2π/T = √(m g l / I_o))
 * applied to the model: the boom of a 3-dof crane, stick and load made
 * negligible (1 g), swings freely in torque mode about its hanging
 * equilibrium; its simulated period must be 2π √(I_o / (m g l)) with
 * I_o = Izz (Table 4.1, 929 kg m²) + m l², m = 635 kg, l = 1.994 m
 * (Table 5.1), to 1e-4 (amplitude 0.02 rad: the finite-amplitude correction
 * θ0²/16 is 2.5e-5). The thesis's own pendulum inertias (833.8, 755.9) were
 * not used in its model (Sec. 4.1), nor here. */
static void t4_pendulum(void **s)
{
    (void)s;
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = FS_FW_3DOF, p.control = FS_FW_CTRL_TORQUE, p.limits = 0;
    p.m[2] = 1e-3;
    const double stick_in[6] = {1e-6, 1e-3, 1e-3, 0, 0, 0};
    memcpy(p.inertia[2], stick_in, sizeof stick_in);
    p.tip_load = 0.0;
    for (int i = 0; i < 5; i++)
        p.bj[i] = 0.0;
    const double phi = atan2(p.com[1][1], p.com[1][0]); /* 4.1° */
    p.q0[1] = -M_PI / 2 - phi + 0.02;
    p.q0[2] = 0.0;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state st;
    fs_fw_state_init(&p, &st);
    fs_fw_command c;
    memset(&c, 0, sizeof c);
    const double h = 1e-3, q_eq = -M_PI / 2 - phi;
    double prev = st.q[1] - q_eq, first = -1, last = -1;
    int crossings = 0;
    for (int k = 0; k < 20000; k++) {
        fs_fw_step(&p, &st, &c, h);
        const double e = st.q[1] - q_eq;
        if (prev > 0 && e <= 0) { /* downward crossing, interpolated */
            const double t = st.t - h * e / (e - prev);
            if (first < 0)
                first = t;
            last = t;
            crossings++;
        }
        prev = e;
    }
    assert_true(crossings >= 5);
    const double T = (last - first) / (crossings - 1);
    const double m = 635.0, l = 1.994, Io = 929.0 + m * l * l;
    assert_close_rel(T, 2 * M_PI * sqrt(Io / (m * 9.81 * l)), 1e-4, 1);
    /* about the thesis's measured boom periods, 3.25 / 3.33 s (Sec. 4.1) */
    assert_true(T > 3.2 && T < 3.4);
}

/* --- T5–T9: Table 6.3 / 6.5 ------------------------------------------ */

static void t5_t9_table_6_3(void **s)
{
    (void)s;
    fs_fw_params p5 = make(FS_FW_5DOF, FS_FW_BASE_FAITHFUL, FS_FW_CTRL_SETPOINT, 0);
    fs_fw_mech m;
    fs_fw_mech_build(&p5, 0, &m);
    const double qi[5] = {0, 0, 0, -90 * D2R, 0};
    const double qd[5] = {10 * D2R, -10 * D2R, -10 * D2R, -70 * D2R, 0};
    double G[5];
    fs_fw_gravity(&m, qi, G);
    assert_close_abs(G[0], 0, 1e-6);
    assert_close_rel(G[1], 140825, 5e-3, 1);
    assert_close_rel(G[2], 58800, 5e-3, 1);
    assert_close_abs(G[3], 0, 1e-6);
    assert_close_abs(G[4], 0, 1e-6);
    fs_fw_gravity(&m, qd, G);
    assert_close_rel(G[1], 136544, 5e-3, 1);
    assert_close_rel(G[2], 55608, 5e-3, 1);

    fs_fw_gains g5, g8;
    fs_fw_control_gains(&p5, 0, p5.qd, &g5);
    /* T7: M diagonal implied by the gains; T8: the gains. */
    assert_close_rel(g5.mii[0], 103111, 1e-2, 1);
    assert_close_rel(g5.mii[1], 121117, 1e-2, 1);
    assert_close_rel(g5.mii[2], 36662, 1e-2, 1);
    const double kp[3] = {91590, 552740, 167314}, kv[3] = {194360, 517480, 156640};
    for (int i = 0; i < 3; i++) {
        assert_close_rel(g5.kp[i], kp[i], 1e-2, 1);
        assert_close_rel(g5.kv[i], kv[i], 1e-2, 1);
        assert_close_rel(g5.kp[i] / g5.kv[i], M_PI * p5.nu[i] / p5.zeta[i], 1e-12, 1);
    }
    /* R2 gains (reference, 1e-9). */
    const double rkp[3] = {92062.2517201, 552484.9088319, 167306.479193};
    const double rkv[3] = {195362.165779, 517239.4366133, 156633.2539698};
    for (int i = 0; i < 3; i++) {
        assert_close_rel(g5.kp[i], rkp[i], 1e-9, 1);
        assert_close_rel(g5.kv[i], rkv[i], 1e-9, 1);
    }
    /* T9: the 8-dof model's gains and feed-forward (Table 6.5) equal 5-dof's. */
    fs_fw_params p8 = make(FS_FW_8DOF, FS_FW_BASE_FAITHFUL, FS_FW_CTRL_SETPOINT, 0);
    fs_fw_control_gains(&p8, 0, p8.qd, &g8);
    for (int i = 0; i < 3; i++) {
        assert_close_rel(g8.kp[i], g5.kp[i], 1e-4, 1);
        assert_close_rel(g8.kv[i], g5.kv[i], 1e-4, 1);
        assert_close_rel(g8.tff[i], g5.tff[i], 1e-4, 1);
    }
    assert_close_rel(g5.tff[1], 136544, 5e-3, 1);
}

static void t10_bounce(void **s)
{
    (void)s;
    fs_fw_params p = make(FS_FW_8DOF, FS_FW_BASE_FAITHFUL, FS_FW_CTRL_SETPOINT, 0);
    fs_fw_state st;
    fs_fw_state_init(&p, &st);
    assert_close_abs(st.q[0], -0.104, 0.5e-3);
    /* The exact mode gives the same static equilibrium. */
    fs_fw_params pe = make(FS_FW_8DOF, FS_FW_BASE_EXACT, FS_FW_CTRL_SETPOINT, 0);
    fs_fw_state se;
    fs_fw_state_init(&pe, &se);
    assert_close_abs(se.q[0], st.q[0], 1e-5);
    assert_close_abs(se.q[2], st.q[2], 1e-5);
}

/* --- R6 / T19: 5-dof set-point run ------------------------------------ */

typedef struct {
    double q[FS_FW_NMAX];
    double min_boom, min_stick, max_swing, head_lo, head_hi;
    double peak_tau[3], settle[3]; /* from the 0.1 s log */
} run_result;

static run_result setpoint_run(const fs_fw_params *p)
{
    fs_fw_state s;
    fs_fw_command c;
    fs_fw_state_init(p, &s);
    fs_fw_command_neutral(p, &c);
    run_result r = {.min_boom = INFINITY,
                    .min_stick = INFINITY,
                    .max_swing = -INFINITY,
                    .head_lo = INFINITY,
                    .head_hi = -INFINITY};
    const int nb = p->nb;
    /* The log starts with the controller's torque at t = 0. */
    fs_fw_gains g;
    double tau0[3], zero[3] = {0, 0, 0};
    fs_fw_control_gains(p, 0, p->qd, &g);
    fs_fw_control_torque(&g, p->qd, zero, s.q + nb, zero, tau0);
    for (int i = 0; i < 3; i++)
        r.peak_tau[i] = fabs(tau0[i]), r.settle[i] = 0.0;
    for (int k = 1; k <= 2000; k++) {
        fs_fw_step(p, &s, &c, 0.01);
        if (k % 10 == 0) { /* the reference logs every 0.1 s */
            for (int i = 0; i < 3; i++) {
                r.peak_tau[i] = fmax(r.peak_tau[i], fabs(s.tau[nb + i]));
                /* 2 % settling: the last logged time outside the band, + 0.1 s */
                if (fabs(s.q[nb + i] - p->qd[i]) > 0.02 * fabs(p->qd[i] - p->q0[i]))
                    r.settle[i] = 0.01 * k + 0.1;
            }
            r.min_boom = fmin(r.min_boom, s.q[nb + 1] / D2R);
            r.min_stick = fmin(r.min_stick, s.q[nb + 2] / D2R);
            r.max_swing = fmax(r.max_swing, s.q[nb] / D2R);
            r.head_lo = fmin(r.head_lo, s.q[nb + 4] / D2R);
            r.head_hi = fmax(r.head_hi, s.q[nb + 4] / D2R);
        }
    }
    assert_int_equal(s.fault, 0);
    memcpy(r.q, s.q, sizeof r.q);
    return r;
}

static void r6_t19_setpoint_5dof(void **s)
{
    (void)s;
    fs_fw_params p = make(FS_FW_5DOF, FS_FW_BASE_FAITHFUL, FS_FW_CTRL_SETPOINT, 0);
    /* τ(0) = (16 068, 39 869, 26 232) (case R6 (docs/models.md F7)). */
    fs_fw_gains g;
    fs_fw_control_gains(&p, 0, p.qd, &g);
    double tau0[3], zero[3] = {0, 0, 0};
    fs_fw_control_torque(&g, p.qd, zero, p.q0, zero, tau0);
    assert_close_abs(tau0[0], 16068, 0.5);
    assert_close_abs(tau0[1], 39869, 0.5);
    assert_close_abs(tau0[2], 26232, 0.5);

    run_result r = setpoint_run(&p);
    const double want[5] = {9.9999951e+00, -1.0003152e+01, -1.0006825e+01, -7.0115509e+01,
                            -4.3435232e-06};
    for (int i = 0; i < 4; i++)
        assert_close_rel(r.q[i] / D2R, want[i], 1e-7, 1);
    assert_close_abs(r.q[4] / D2R, want[4], 1e-12);
    /* Overshoots and head excursion (case R6 (docs/models.md F7)). */
    assert_close_abs(r.min_boom, -10.105, 5e-4);
    assert_close_abs(r.min_stick, -10.489, 5e-4);
    assert_true(r.max_swing <= 10.0 + 1e-6); /* swing: no overshoot */
    assert_close_abs(r.head_lo, -4.44, 5e-3);
    assert_close_abs(r.head_hi, 3.22, 5e-3);
    /* Spec R6: peak |τ| swing 16 068 (t = 0), boom 153 840, stick 64 117 N·m;
     * 2 % settling swing 6.2 s, boom 2.2 s, stick 3.8 s. */
    assert_close_abs(r.peak_tau[0], 16068, 0.5);
    assert_close_abs(r.peak_tau[1], 153840, 0.5);
    assert_close_abs(r.peak_tau[2], 64117, 0.5);
    print_message("settling %.1f %.1f %.1f s\n", r.settle[0], r.settle[1], r.settle[2]);
    assert_close_abs(r.settle[0], 6.2, 0.1 + 1e-9);
    assert_close_abs(r.settle[1], 2.2, 0.1 + 1e-9);
    assert_close_abs(r.settle[2], 3.8, 0.1 + 1e-9);
    /* T19: settled within 0.05°, the pin near −70°, the head at 0. */
    for (int i = 0; i < 3; i++)
        assert_close_abs(r.q[i], p.qd[i], 0.05 * D2R);
    assert_close_abs(r.q[3] / D2R, -70.0, 0.5);
    assert_close_abs(r.q[4] / D2R, 0.0, 0.01);
}

/* --- R7 / T20: 8-dof set-point run ------------------------------------ */

static void r7_t20_setpoint_8dof(void **s)
{
    (void)s;
    fs_fw_params p = make(FS_FW_8DOF, FS_FW_BASE_FAITHFUL, FS_FW_CTRL_SETPOINT, 0);
    run_result r = setpoint_run(&p);
    const double want[8] = {-1.0393067e-01, -2.9483305e-01, 1.7604040e+00,  9.9777982e+00,
                            -9.9038547e+00, -9.8256503e+00, -6.8681804e+01, -1.4753832e-02};
    assert_close_rel(r.q[0], want[0], 1e-7, 1);
    for (int i = 1; i < 8; i++)
        assert_close_rel(r.q[i] / D2R, want[i], 1e-7, 1);
    /* T20: a small but non-zero steady-state error on the powered joints
     * (case R7: swing 0.022°, boom −0.096°, stick −0.174°). */
    double e[3];
    for (int i = 0; i < 3; i++)
        e[i] = (p.qd[i] - r.q[3 + i]) / D2R;
    assert_close_abs(e[0], 0.022, 5e-4);
    assert_close_abs(e[1], -0.096, 5e-4);
    assert_close_abs(e[2], -0.174, 5e-4);
    /* Faithful and exact base modes agree within 0.01°. */
    fs_fw_params pe = make(FS_FW_8DOF, FS_FW_BASE_EXACT, FS_FW_CTRL_SETPOINT, 0);
    run_result re = setpoint_run(&pe);
    for (int i = 1; i < 8; i++)
        assert_close_abs(re.q[i] / D2R, r.q[i] / D2R, 0.01);
}

/* --- R8: base modes with the arm locked --------------------------------- */

static double det3(const double a[9])
{
    return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
           a[2] * (a[3] * a[7] - a[4] * a[6]);
}

static void r8_base_modes(void **s)
{
    (void)s;
    fs_fw_params p = make(FS_FW_8DOF, FS_FW_BASE_FAITHFUL, FS_FW_CTRL_SETPOINT, 0);
    fs_fw_state st;
    fs_fw_state_init(&p, &st);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0, &m);
    double M[64], mb[9];
    fs_fw_mass_matrix(&m, st.q, 1, M);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            mb[3 * i + j] = M[8 * i + j];
    const double k[3] = {p.k_z, p.k_roll, p.k_pitch};
    /* Each reference frequency is a root of det(K − ω² M_bb): the
     * determinant changes sign across f (1 ± 1e-6). */
    const double f[3] = {0.803193, 1.6141576, 2.2948721};
    for (int r = 0; r < 3; r++) {
        double d[2];
        for (int side = 0; side < 2; side++) {
            double w = 2 * M_PI * f[r] * (side ? 1 + 1e-6 : 1 - 1e-6), a[9];
            for (int i = 0; i < 9; i++)
                a[i] = -w * w * mb[i] + (i % 4 == 0 ? k[i / 4] : 0.0);
            d[side] = det3(a);
        }
        assert_true(d[0] * d[1] < 0.0);
    }
    /* Pure bounce √(k_z / M_tot) = 1.546 Hz. */
    assert_close_rel(sqrt(p.k_z / 20480.0) / (2 * M_PI), 1.546, 1e-3, 1);
}

/* --- R9: energy conservation in exact mode ------------------------------ */

static double energy_drift(fs_fw_base_mode mode, double h)
{
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = FS_FW_8DOF, p.base_mode = mode, p.control = FS_FW_CTRL_TORQUE;
    p.limits = 0;
    p.b_z = p.b_roll = p.b_pitch = 0.0;
    for (int i = 0; i < 5; i++)
        p.bj[i] = 0.0;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    const double q8[8] = {-0.1, 0.01, 0.02, 0.3, 0.2, -1.2, -0.5, 0.4};
    const double qd8[8] = {0.05, -0.02, 0.03, 0.3, -0.2, 0.4, 0.5, -0.6};
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    memcpy(s.q, q8, sizeof q8);
    memcpy(s.qd, qd8, sizeof qd8);
    fs_fw_command c;
    memset(&c, 0, sizeof c); /* no control torques */
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0, &m);
    double e0 = fs_fw_energy(&p, &m, s.q, s.qd), worst = 0;
    for (int k = 0; k < (int)lround(1.0 / h); k++) {
        fs_fw_step(&p, &s, &c, h);
        worst = fmax(worst, fabs(fs_fw_energy(&p, &m, s.q, s.qd) - e0));
    }
    return worst;
}

static void r9_energy(void **s)
{
    (void)s;
    double d1 = energy_drift(FS_FW_BASE_EXACT, 0.01), d2 = energy_drift(FS_FW_BASE_EXACT, 0.005);
    /* Spec R9: 0.0127 J at h = 0.01 s and 0.00086 J at h = 0.005 s. */
    assert_close_rel(d1, 0.0127, 0.02, 1e-9);
    assert_close_rel(d2, 0.00086, 0.02, 1e-9);
    assert_true(d1 / d2 > 12.0); /* O(h⁴) */
    /* Faithful mode drifts about 130–200 J whatever h: a property of the
     * thesis's small-angle base, not of the integrator. */
    double f1 = energy_drift(FS_FW_BASE_FAITHFUL, 0.01),
           f2 = energy_drift(FS_FW_BASE_FAITHFUL, 0.005);
    assert_true(f1 > 130.0 && f1 < 200.0);
    assert_close_rel(f2, f1, 0.01, 1);
}

/* --- R10 / T18: open-loop replay of the Ch.5 trajectory ----------------- */

typedef struct {
    const fs_fw_params *p;
    fs_fw_mech m;
} replay_ctx;

static void quintic(double x0, double x1, double tf, double t, double o[3])
{
    double s = fmin(fmax(t / tf, 0), 1), dx = x1 - x0;
    o[0] = x0 + dx * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
    o[1] = dx / tf * (30 * s * s - 60 * s * s * s + 30 * s * s * s * s);
    o[2] = dx / (tf * tf) * (60 * s - 180 * s * s + 120 * s * s * s);
}

static void desired(const fs_fw_params *p, double t, double q[3], double qd[3], double qdd[3])
{
    double sw[3], xb[3], xs[3], b[3], st[3];
    quintic(0, 90 * D2R, 12, t, sw);
    quintic(p->xb_min, p->xb_max, 12, t, xb);
    quintic(p->xs_min, p->xs_max, 12, t, xs);
    assert_int_equal(fs_fw_boom_from_piston(p, xb[0], xb[1], xb[2], b), 0);
    assert_int_equal(fs_fw_stick_from_piston(p, xs[0], xs[1], xs[2], st), 0);
    q[0] = sw[0], qd[0] = sw[1], qdd[0] = sw[2];
    q[1] = b[0], qd[1] = b[1], qdd[1] = b[2];
    q[2] = st[0], qd[2] = st[1], qdd[2] = st[2];
}

static void replay_accel(void *vctx, double t, const double *q, const double *qd, double *qdd)
{
    replay_ctx *c = vctx;
    double a[3], b[3], d[3], tau[3];
    desired(c->p, t, a, b, d);
    fs_fw_ne(&c->m, a, b, d, c->p->g, tau); /* inverse dynamics of the plan */
    assert_int_equal(fs_fw_forward_dynamics(&c->m, q, qd, tau, qdd), 0);
}

static double replay(double load, double roll)
{
    fs_fw_params p = make(FS_FW_3DOF, FS_FW_BASE_FAITHFUL, FS_FW_CTRL_TORQUE, 0);
    replay_ctx c = {.p = &p};
    fs_fw_mech_fixed(&p, load, roll, 0, &c.m);
    double q[3], qd[3], qdd[3], worst = 0;
    desired(&p, 0, q, qd, qdd);
    for (int k = 0; k < 1200; k++) {
        fs_rkn4_step(replay_accel, &c, 3, 0.01 * k, 0.01, q, qd);
        double a[3], b[3], d[3];
        desired(&p, 0.01 * (k + 1), a, b, d);
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(q[i] - a[i]));
    }
    return worst / D2R;
}

static void r10_t18_replay(void **s)
{
    (void)s;
    double e0 = replay(0, 0), e1 = replay(1500, 0), e2 = replay(1500, 20 * D2R);
    /* Spec R10: 7.3e−6°, 4.3e−6°, 1.3e−5°; T18: < 1e−3°. */
    assert_close_rel(e0, 7.3e-6, 0.02, 1e-12);
    assert_close_rel(e1, 4.3e-6, 0.02, 1e-12);
    assert_close_rel(e2, 1.3e-5, 0.04, 1e-12);
    assert_true(fmax(e0, fmax(e1, e2)) < 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(t1_t3_tires),          cmocka_unit_test(t4_pendulum),
        cmocka_unit_test(t5_t9_table_6_3),      cmocka_unit_test(t10_bounce),
        cmocka_unit_test(r6_t19_setpoint_5dof), cmocka_unit_test(r7_t20_setpoint_8dof),
        cmocka_unit_test(r8_base_modes),        cmocka_unit_test(r9_energy),
        cmocka_unit_test(r10_t18_replay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
