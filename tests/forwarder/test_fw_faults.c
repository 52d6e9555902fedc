/* test_fw_faults.c — the forwarder's injectable faults (fw_faults.h)
 * against what the valve law and the actuator areas say by hand:
 *   - reduced supply and a line losing pressure: the steady boom speed at
 *     full spool is the orifice law's with P_s replaced by the reduced
 *     pressure (the same hand formula as test_fw_model's healthy case), and
 *     only the faulted function slows;
 *   - joystick mode: the set-point rate at full deflection is
 *     rate_max √(p/P_op) (valve law, unloaded), the actuator torque is
 *     capped at p A |∂x/∂q| and a load that needs more makes the boom sag;
 *   - a stuck spool: the function keeps the speed of the stuck spool,
 *     whatever the joystick says, and clearing it gives control back;
 *   - a reset clears every fault; out-of-range faults are refused. */
#include "fs_test.h"

#include "fw_thesis_ground.h"

#include <string.h>

#include "forwarder/forwarder.h"
#include "forwarder/fw_dynamics.h"
#include "forwarder/fw_hydraulics.h"
#include "forwarder/fw_kinematics.h"

#define D2R (M_PI / 180.0)

static const fs_model *M = &fs_forwarder_model;

static fs_fw_params params(fs_fw_control control, double tree)
{
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = FS_FW_5DOF, p.control = control, p.limits = 1;
    p.q0[0] = 0.0, p.q0[1] = 20 * D2R, p.q0[2] = -100 * D2R, p.q0_pin_hanging = 1;
    p.tree_mass = tree;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    return p;
}

static void inject(const fs_fw_params *p, fs_fw_state *s, uint32_t kind, uint32_t target,
                   double value, int clear)
{
    fs_fault f = {.kind = kind, .target = target, .clear = (uint32_t)clear, .value = value};
    const char *why = NULL;
    assert_int_equal(fs_fault_check(M, &f, &why), 0);
    M->fault(p, s, &f);
}

/* The orifice law's steady piston speed at full spool against force F with
 * supply pressure ps (meter-in K√(ps − pA) = A_a v, meter-out
 * K√(pB − Pt) = A_b v, pA A_a − pB A_b = F; edge and check in series). */
static double orifice_speed(const fs_fw_params *p, int i, double ps, double F)
{
    double aa, ab;
    fs_fw_hyd_areas(p, i, &aa, &ab);
    const double si = 1e-3 / 60.0 / sqrt(1e5);
    double ke = M_SQRT2 * p->c_valve * si, kc = p->k_check * si;
    double K = 1.0 / sqrt(1.0 / (ke * ke) + 1.0 / (kc * kc));
    return K * sqrt((ps * aa - p->p_tank * ab - F) / (aa * aa * aa + ab * ab * ab));
}

/* Boom raised at full spool for 1.5 s from the start, with a fault (kind <
 * 0: none) injected before the first step; the measured piston speed and
 * the orifice law's for pressure frac · P_s at the reached pose. */
static double boom_raise(int kind, uint32_t target, double frac, double boom_axis,
                         double stick_axis, double *predicted, double *stick_rate)
{
    fs_fw_params p = params(FS_FW_CTRL_HYDRAULIC, 0);
    p.pump_flow_max = 0.0; /* no pump limit: each valve alone decides its function's flow */
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    if (kind >= 0)
        inject(&p, &st, (uint32_t)kind, target, frac, 0);
    c.axis[1] = boom_axis;
    c.axis[2] = stick_axis;
    for (int k = 0; k < 1500; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    assert_int_equal(st.fault, 0);
    fs_fw_obs o;
    fs_fw_observe(&p, &st, &o);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0, &m);
    double G[5];
    fs_fw_gravity(&m, st.q, G);
    fs_fw_hyd_kin k;
    fs_fw_hyd_kinematics(&p, st.q, st.qd, &k);
    const double boom_frac = kind == FS_FW_FAULT_SUPPLY || target == 1 ? frac : 1.0;
    *predicted = orifice_speed(&p, 1, boom_frac * p.p_supply, G[1] / k.dxdq[1]);
    *stick_rate = o.piston_rate[1];
    return o.piston_rate[0];
}

static void reduced_supply_slows_as_the_valve_law_says(void **s)
{
    (void)s;
    double pred, stick0, stick1, stick2;
    double v0 = boom_raise(-1, 0, 1.0, 1.0, 0.0, &pred, &stick0);
    assert_close_rel(v0, pred, 0.03, 1e-3);
    double v1 = boom_raise(FS_FW_FAULT_SUPPLY, 0, 0.6, 1.0, 0.0, &pred, &stick1);
    print_message("boom at full spool: %.4f m/s healthy, %.4f m/s at 60 %% supply (law %.4f)\n", v0,
                  v1, pred);
    assert_close_rel(v1, pred, 0.03, 1e-3);
    assert_true(v1 < 0.9 * v0);
    /* A line loss on the boom alone: the boom as slow as with the supply
     * reduced; the stick, moved alone, exactly as healthy (the boom's
     * closed valve passes nothing, whatever pressure reaches it). */
    double v2 = boom_raise(FS_FW_FAULT_LINE, 1, 0.6, 1.0, 0.0, &pred, &stick2);
    assert_close_rel(v2, pred, 0.03, 1e-3);
    boom_raise(-1, 0, 1.0, 0.0, 0.3, &pred, &stick0);
    boom_raise(FS_FW_FAULT_LINE, 1, 0.6, 0.0, 0.3, &pred, &stick2);
    boom_raise(FS_FW_FAULT_SUPPLY, 0, 0.6, 0.0, 0.3, &pred, &stick1);
    assert_true(stick2 == stick0);
    print_message("stick alone: %.4f m/s healthy, %.4f m/s at 60 %% supply\n", stick0, stick1);
    assert_true(fabs(stick1) < 0.9 * fabs(stick0)); /* the reduced supply slows the stick too */
}

static void stuck_spool_keeps_its_speed(void **s)
{
    (void)s;
    fs_fw_params p = params(FS_FW_CTRL_HYDRAULIC, 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    c.axis[1] = 0.5;
    for (int k = 0; k < 800; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_obs o0, o1;
    fs_fw_observe(&p, &st, &o0);
    const double spool = st.spool[1];
    inject(&p, &st, FS_FW_FAULT_STUCK, 1, 0, 0);
    c.axis[1] = -1.0; /* the operator pulls back: nothing happens */
    for (int k = 0; k < 400; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_observe(&p, &st, &o1);
    assert_true(st.spool[1] == spool); /* held exactly */
    print_message("boom piston %.4f m/s before, %.4f m/s 0.4 s after the spool stuck\n",
                  o0.piston_rate[0], o1.piston_rate[0]);
    assert_true(o0.piston_rate[0] > 0.01);
    assert_close_rel(o1.piston_rate[0], o0.piston_rate[0], 0.05, 1e-3);
    /* Cleared: the spool follows the stick again and the boom lowers. */
    inject(&p, &st, FS_FW_FAULT_STUCK, 1, 0, 1);
    for (int k = 0; k < 400; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_observe(&p, &st, &o1);
    assert_true(o1.piston_rate[0] < 0.0);
}

static void joystick_stuck_and_derated_rates(void **s)
{
    (void)s;
    fs_fw_params p = params(FS_FW_CTRL_JOYSTICK, 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    /* Reduced supply: full swing moves the set-point at rate_max √0.49. */
    inject(&p, &st, FS_FW_FAULT_SUPPLY, 0, 0.49, 0);
    c.axis[0] = 1.0;
    fs_fw_step(&p, &st, &c, 1e-3);
    assert_close_rel(st.qs_rate[0], p.rate_max[0] * 0.7, 1e-12, 0);
    inject(&p, &st, FS_FW_FAULT_SUPPLY, 0, 0, 1);
    /* Swing at half stick, then its spool sticks: the set-point keeps
     * moving at 0.5 rate_max while the stick says the opposite, and the
     * swing's velocity settles on that rate. */
    c.axis[0] = 0.5;
    for (int k = 0; k < 200; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    inject(&p, &st, FS_FW_FAULT_STUCK, 0, 0, 0);
    c.axis[0] = -1.0;
    for (int k = 0; k < 1500; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    assert_close_rel(st.qs_rate[0], 0.5 * p.rate_max[0], 1e-12, 0);
    fs_fw_obs o;
    fs_fw_observe(&p, &st, &o);
    assert_close_rel(o.qd[0], 0.5 * p.rate_max[0], 0.02, 0);
}

static void joystick_pressure_caps_the_force(void **s)
{
    (void)s;
    const double tree = 800.0, frac = 0.2;
    fs_fw_params p = params(FS_FW_CTRL_JOYSTICK, tree);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    for (int k = 0; k < 500; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_obs o0;
    fs_fw_observe(&p, &st, &o0);
    /* The cap at this pose: p A_b |∂x_b/∂q2| with p = 0.2 P_op. */
    fs_fw_hyd_kin k;
    const double zero[3] = {0, 0, 0};
    fs_fw_hyd_kinematics(&p, o0.q, zero, &k);
    const double cap = frac * p.p_supply * p.area_b * fabs(k.dxdq[1]);
    print_message("boom holds %.0f N m; at 20 %% pressure it can give %.0f N m\n", o0.tau[1], cap);
    assert_true(fabs(o0.tau[1]) > 1.2 * cap); /* the load needs more than the fault leaves */
    inject(&p, &st, FS_FW_FAULT_LINE, 1, frac, 0);
    fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_obs o1;
    fs_fw_observe(&p, &st, &o1);
    fs_fw_hyd_kinematics(&p, o1.q, zero, &k);
    assert_close_rel(fabs(o1.tau[1]), frac * p.p_supply * p.area_b * fabs(k.dxdq[1]), 1e-12, 0);
    for (int i = 0; i < 300; i++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_observe(&p, &st, &o1);
    assert_true(o1.q[1] < o0.q[1] - 0.01); /* the boom sags */
    /* The swing and stick are untouched: their torques keep the hold. */
    assert_true(st.faults.line_mask == 2u);
}

static void reset_clears_and_checks_refuse(void **s)
{
    (void)s;
    fs_fw_params p = params(FS_FW_CTRL_JOYSTICK, 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    inject(&p, &st, FS_FW_FAULT_LINE, 2, 0.5, 0);
    inject(&p, &st, FS_FW_FAULT_STUCK, 0, 0, 0);
    assert_true(fs_fw_faults_any(&st.faults));
    c.reset++;
    fs_fw_step(&p, &st, &c, 1e-3);
    assert_false(fs_fw_faults_any(&st.faults));
    const char *why = NULL;
    fs_fault bad[] = {{.kind = 3},
                      {.kind = 0, .target = 3, .value = 0.5},
                      {.kind = 0, .target = 0, .value = 0.0},
                      {.kind = 2, .target = 1, .value = 0.5},
                      {.kind = 2, .target = 0, .value = 1.5},
                      {.kind = 0, .value = NAN}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(fs_fault_check(M, &bad[i], &why), -1);
    assert_int_equal(fs_fault_kind_find(M, "stuck_spool"), FS_FW_FAULT_STUCK);
    assert_int_equal(fs_fault_kind_find(M, "stuck"), -1);
}

/* No fault, no change: a run with a fault injected and cleared before the
 * first step is the healthy run bit for bit. */
static void healthy_is_unchanged(void **s)
{
    (void)s;
    fs_fw_params p = params(FS_FW_CTRL_HYDRAULIC, 300);
    fs_fw_state a, b;
    fs_fw_command c;
    fs_fw_state_init(&p, &a);
    fs_fw_state_init(&p, &b);
    inject(&p, &b, FS_FW_FAULT_SUPPLY, 0, 0.5, 0);
    inject(&p, &b, FS_FW_FAULT_SUPPLY, 0, 0, 1);
    fs_fw_command_neutral(&p, &c);
    c.axis[0] = 0.7, c.axis[1] = -0.3;
    for (int k = 0; k < 300; k++) {
        fs_fw_step(&p, &a, &c, 1e-3);
        fs_fw_step(&p, &b, &c, 1e-3);
    }
    assert_memory_equal(&a, &b, sizeof a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reduced_supply_slows_as_the_valve_law_says),
        cmocka_unit_test(stuck_spool_keeps_its_speed),
        cmocka_unit_test(joystick_stuck_and_derated_rates),
        cmocka_unit_test(joystick_pressure_caps_the_force),
        cmocka_unit_test(reset_clears_and_checks_refuse),
        cmocka_unit_test(healthy_is_unchanged),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
