/* test_fw_model.c — model-level properties: inverse ∘ forward
 * dynamics is the identity for every variant; M is symmetric positive
 * definite; the hydraulic mode holds a load with the valve closed and reaches
 * the orifice-law speed with it open (slower with a heavy tree); runs are
 * bit-identical; the joystick modes move the set-point as specified; bad
 * parameters are refused; the field tables describe the structs. */
#include "fs_test.h"

#include "fw_thesis_ground.h"

#include <string.h>

#include "core/linalg.h"
#include "forwarder/forwarder.h"
#include "forwarder/fw_hydraulics.h"
#include "forwarder/fw_kinematics.h"

#define D2R (M_PI / 180.0)

static fs_fw_params make(fs_fw_variant v, fs_fw_base_mode bm, fs_fw_control c)
{
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = v, p.base_mode = bm, p.control = c;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    return p;
}

/* Deterministic pseudo-random numbers in [-1, 1] (no libc rand state). */
static double urand(uint64_t *x)
{
    *x = *x * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*x >> 11) / (double)(1ull << 52) - 1.0;
}

static void random_state(const fs_fw_params *p, uint64_t *seed, double *q, double *qd, double *T)
{
    for (int i = 0; i < p->n; i++) {
        q[i] = (i < p->nb) ? 0.05 * urand(seed) : 1.5 * urand(seed);
        qd[i] = 0.8 * urand(seed);
        T[i] = 5e4 * urand(seed);
    }
    if (p->nb)
        q[0] = -0.1 + 0.02 * urand(seed);
}

static const struct {
    fs_fw_variant v;
    fs_fw_base_mode b;
} variants[] = {{FS_FW_3DOF, FS_FW_BASE_EXACT},    {FS_FW_5DOF, FS_FW_BASE_EXACT},
                {FS_FW_6DOF, FS_FW_BASE_EXACT},    {FS_FW_8DOF, FS_FW_BASE_EXACT},
                {FS_FW_6DOF, FS_FW_BASE_FAITHFUL}, {FS_FW_8DOF, FS_FW_BASE_FAITHFUL}};

static void inverse_forward_identity(void **s)
{
    (void)s;
    uint64_t seed = 42;
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        fs_fw_params p = make(variants[v].v, variants[v].b, FS_FW_CTRL_TORQUE);
        for (double load = 0; load <= 1500; load += 750) {
            fs_fw_mech m;
            fs_fw_mech_build(&p, load, &m);
            for (int trial = 0; trial < 20; trial++) {
                double q[8], qd[8], T[8], qdd[8], back[8], M[64], h[8];
                random_state(&p, &seed, q, qd, T);
                assert_int_equal(fs_fw_forward_dynamics(&m, q, qd, T, qdd), 0);
                if (p.compliant && p.base_mode == FS_FW_BASE_FAITHFUL) {
                    /* The faithful model's equations are its symmetrised M
                     * (thesis Eq. 3.51–3.52, 3.72, App. B, docs/models.md F3), not the raw NE rows.
                     */
                    fs_fw_mass_matrix(&m, q, 1, M);
                    fs_fw_bias(&m, q, qd, h);
                    for (int i = 0; i < p.n; i++) {
                        back[i] = h[i];
                        for (int j = 0; j < p.n; j++)
                            back[i] += M[i * p.n + j] * qdd[j];
                    }
                } else {
                    /* Newton–Euler inverse dynamics plus friction. */
                    fs_fw_ne(&m, q, qd, qdd, p.g, back);
                    for (int i = 0; i < p.n_arm; i++)
                        back[p.nb + i] += m.bj[i] * qd[p.nb + i];
                }
                double scale = 0;
                for (int i = 0; i < p.n; i++)
                    scale = fmax(scale, fabs(T[i]));
                for (int i = 0; i < p.n; i++)
                    assert_close_abs(back[i], T[i], 1e-9 * scale);
            }
        }
    }
}

/* The eval cache of one step: the first configuration anchors the trig,
 * later ones (RKN stages, within ~h q̇) take theirs by angle sums. Against a
 * fresh cache (libm trig) at the same configuration the accelerations agree
 * to round-off; far from the anchor (beyond 1/16 rad) libm is used. The
 * cylinder geometry from the reused trig equals the libm one likewise. */
static void anchored_trig_matches_libm(void **s)
{
    (void)s;
    uint64_t seed = 11;
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        fs_fw_params p = make(variants[v].v, variants[v].b, FS_FW_CTRL_TORQUE);
        fs_fw_mech m;
        fs_fw_mech_build(&p, 545, &m);
        for (int trial = 0; trial < 20; trial++) {
            double q0[8], qd[8], T[8], q[8], a0[8], a1[8], a2[8];
            random_state(&p, &seed, q0, qd, T);
            const double step = trial % 2 ? 2e-3 : 0.2; /* a stage, or past the anchor */
            for (int i = 0; i < p.n; i++)
                q[i] = q0[i] + step * urand(&seed);
            fs_fw_eval_cache c, fresh;
            c.valid = 0, fresh.valid = 0;
            assert_int_equal(fs_fw_forward_dynamics_cached(&m, &c, q0, qd, T, a0), 0);
            assert_int_equal(fs_fw_forward_dynamics_cached(&m, &c, q, qd, T, a1), 0);
            assert_int_equal(fs_fw_forward_dynamics_cached(&m, &fresh, q, qd, T, a2), 0);
            double scale = 0;
            for (int i = 0; i < p.n; i++)
                scale = fmax(scale, fabs(a2[i]));
            for (int i = 0; i < p.n; i++)
                assert_close_abs(a1[i], a2[i], 1e-12 * scale);
            const fs_fw_kin *k = fs_fw_eval_at(&m, &c, q);
            assert_non_null(k);
            fs_fw_hyd_kin hc, hl;
            fs_fw_hyd_kinematics_cs(&p, q + p.nb, k->c, k->s, qd + p.nb, &hc);
            fs_fw_hyd_kinematics(&p, q + p.nb, qd + p.nb, &hl);
            for (int i = 0; i < 3; i++) {
                assert_close_rel(hc.x[i], hl.x[i], 1e-14, 1e-14);
                assert_close_abs(hc.dxdq[i], hl.dxdq[i], 1e-14);
            }
        }
    }
}

/* The fast path's shapes compiled with Table 3.1's twists and origin kinds
 * as constants (fs_fw_mech.table_links) give the very bits of the same code
 * reading them from the mechanism: bias, M under both rules, every variant
 * and base mode, with and without load. */
static void compiled_shapes_bit_identical(void **s)
{
    (void)s;
    uint64_t seed = 11;
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        fs_fw_params p = make(variants[v].v, variants[v].b, FS_FW_CTRL_TORQUE);
        for (double load = 0; load <= 1500; load += 1500) {
            fs_fw_mech m, g;
            fs_fw_mech_build(&p, load, &m);
            assert_true(m.table_links); /* every variant is Table 3.1's arm */
            g = m;
            g.table_links = 0;
            for (int trial = 0; trial < 50; trial++) {
                double q[8], qd[8], T[8], h1[8], h2[8], M1[64], M2[64];
                random_state(&p, &seed, q, qd, T);
                fs_fw_bias_fast(&m, q, qd, h1);
                fs_fw_bias_fast(&g, q, qd, h2);
                assert_memory_equal(h1, h2, sizeof(double) * (size_t)p.n);
                for (int sym = 0; sym < 2; sym++) {
                    fs_fw_mass_matrix_crba(&m, q, sym, M1);
                    fs_fw_mass_matrix_crba(&g, q, sym, M2);
                    assert_memory_equal(M1, M2, sizeof(double) * (size_t)(p.n * p.n));
                }
            }
        }
    }
}

/* The mechanism finalize keeps in the params (fs_fw_params.mech) steps the
 * machine to the very bits of one rebuilt every step (finalized = 0 makes
 * fs_fw_mech_for build it): every variant in hydraulic and joystick mode,
 * through a tree picked up (a load the cached mechanism does not carry) and
 * put down again. */
static void cached_mechanism_bit_identical(void **s)
{
    (void)s;
    static const fs_fw_control ctl[2] = {FS_FW_CTRL_HYDRAULIC, FS_FW_CTRL_JOYSTICK};
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        for (int k = 0; k < 2; k++) {
            static fs_fw_params p, r;
            p = make(variants[v].v, variants[v].b, ctl[k]);
            r = p;
            r.finalized = 0;
            assert_true(p.mech_load == fs_fw_carried_load(&p, p.tree_mass));
            static fs_fw_state a, b;
            fs_fw_state_init(&p, &a);
            b = a;
            fs_fw_command c;
            fs_fw_command_neutral(&p, &c);
            for (int n = 0; n < 1500; n++) {
                const double t = n * 1e-3;
                c.axis[0] = 0.6 * sin(2.0 * t), c.axis[1] = -0.5 * cos(3.0 * t);
                c.axis[2] = 0.7 * sin(1.5 * t + 1.0);
                c.tree_mass = n >= 500 && n < 1000 ? 450.0 : p.tree_mass;
                fs_fw_step(&p, &a, &c, 1e-3);
                fs_fw_step(&r, &b, &c, 1e-3);
                assert_memory_equal(&a, &b, sizeof a);
            }
            assert_false(a.fault);
        }
    }
}

static void mass_matrix_spd(void **s)
{
    (void)s;
    uint64_t seed = 7;
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        fs_fw_params p = make(variants[v].v, variants[v].b, FS_FW_CTRL_TORQUE);
        fs_fw_mech m;
        fs_fw_mech_build(&p, 545, &m);
        for (int trial = 0; trial < 50; trial++) {
            double q[8], qd[8], T[8], M[64], L[64];
            random_state(&p, &seed, q, qd, T);
            fs_fw_mass_matrix(&m, q, 1, M);
            for (int i = 0; i < p.n; i++)
                for (int j = 0; j < p.n; j++)
                    assert_true(M[i * p.n + j] == M[j * p.n + i]);
            assert_int_equal(fs_cholesky_factor(p.n, M, L), 0);
            /* The fast bias equals the reference Newton–Euler bias. */
            double hf[8], hs[8];
            fs_fw_bias_fast(&m, q, qd, hf);
            fs_fw_bias(&m, q, qd, hs);
            for (int i = 0; i < p.n; i++)
                assert_close_abs(hf[i], hs[i], 1e-10 * (1e3 + fabs(hs[i])));
            /* Second implementation: composite rigid bodies, both rules. */
            for (int sym = 0; sym < 2; sym++) {
                double Mn[64], Mc[64];
                fs_fw_mass_matrix(&m, q, sym, Mn);
                fs_fw_mass_matrix_crba(&m, q, sym, Mc);
                for (int i = 0; i < p.n * p.n; i++)
                    assert_close_abs(Mc[i], Mn[i], 1e-10 * fabs(Mn[(i / p.n) * (p.n + 1)]));
            }
            /* Independent check: vᵀ M v > 0 for random v. */
            for (int r = 0; r < 5; r++) {
                double v8[8], e = 0;
                for (int i = 0; i < p.n; i++)
                    v8[i] = urand(&seed);
                for (int i = 0; i < p.n; i++)
                    for (int j = 0; j < p.n; j++)
                        e += v8[i] * M[i * p.n + j] * v8[j];
                assert_true(e > 0);
            }
            /* Exact mode / fixed base: the raw ∂Q/∂q̈ is symmetric itself. */
            if (!(p.compliant && p.base_mode == FS_FW_BASE_FAITHFUL)) {
                double raw[64], col[8], e8[8] = {0};
                for (int j = 0; j < p.n; j++) {
                    e8[j] = 1;
                    fs_fw_ne(&m, q, NULL, e8, 0.0, col);
                    e8[j] = 0;
                    for (int i = 0; i < p.n; i++)
                        raw[i * p.n + j] = col[i];
                }
                for (int i = 0; i < p.n; i++)
                    for (int j = 0; j < p.n; j++)
                        assert_close_abs(raw[i * p.n + j], raw[j * p.n + i],
                                         1e-9 * fabs(raw[i * p.n + i]));
            }
        }
    }
}

/* --- hydraulic mode ---------------------------------------------------- */

static fs_fw_params hydraulic(fs_fw_variant v, double tree)
{
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = v, p.control = FS_FW_CTRL_HYDRAULIC, p.limits = 1;
    /* A working pose well inside the limits, pendulums hanging. */
    p.q0[0] = 0.0, p.q0[1] = 20 * D2R, p.q0[2] = -100 * D2R, p.q0_pin_hanging = 1;
    p.tree_mass = tree;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    return p;
}

static void hydraulic_holds_load(void **s)
{
    (void)s;
    fs_fw_params p = hydraulic(FS_FW_5DOF, 800);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    fs_fw_obs o0, o1;
    fs_fw_observe(&p, &st, &o0);
    for (int k = 0; k < 5000; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_observe(&p, &st, &o1);
    assert_int_equal(st.fault, 0);
    /* 5 s with the spools centred: the pistons creep only by the leakage
     * (< 0.5 mm) and the pressures balance gravity. */
    for (int i = 0; i < 2; i++)
        assert_close_abs(o1.piston[i], o0.piston[i], 0.5e-3);
    assert_close_abs(o1.q[0], o0.q[0], 1e-5);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 800, &m);
    double G[5];
    fs_fw_gravity(&m, st.q, G);
    fs_fw_hyd_kin k;
    fs_fw_hyd_kinematics(&p, st.q, st.qd, &k);
    for (int i = 1; i < 3; i++) {
        double aa, ab;
        fs_fw_hyd_areas(&p, i, &aa, &ab);
        double f = o1.p_a[i] * aa - o1.p_b[i] * ab;
        assert_close_rel(f, G[i] / k.dxdq[i], 5e-3, 1e3);
    }
}

/* Steady piston speed of a cylinder whose spool is fully open against force
 * F, from the orifice law alone: meter-in K√(Ps − pA) = A_a v, meter-out
 * K√(pB − Pt) = A_b v, pA A_a − pB A_b = F. */
static double orifice_speed(const fs_fw_params *p, int i, double F)
{
    double aa, ab;
    fs_fw_hyd_areas(p, i, &aa, &ab);
    const double si = 1e-3 / 60.0 / sqrt(1e5);
    double ke = M_SQRT2 * p->c_valve * si, kc = p->k_check * si;
    double K = 1.0 / sqrt(1.0 / (ke * ke) + 1.0 / (kc * kc));
    return K * sqrt((p->p_supply * aa - p->p_tank * ab - F) / (aa * aa * aa + ab * ab * ab));
}

static double boom_speed_run(double tree, double *predicted)
{
    fs_fw_params p = hydraulic(FS_FW_5DOF, tree);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    c.axis[1] = 1.0; /* boom spool fully open: raise */
    for (int k = 0; k < 1500; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    assert_int_equal(st.fault, 0);
    fs_fw_obs o;
    fs_fw_observe(&p, &st, &o);
    /* Quasi-static load on the piston: gravity at the current pose. */
    fs_fw_mech m;
    fs_fw_mech_build(&p, tree, &m);
    double G[5];
    fs_fw_gravity(&m, st.q, G);
    fs_fw_hyd_kin k;
    fs_fw_hyd_kinematics(&p, st.q, st.qd, &k);
    *predicted = orifice_speed(&p, 1, G[1] / k.dxdq[1]);
    return o.piston_rate[0];
}

static void hydraulic_flow_limited_speed(void **s)
{
    (void)s;
    double pred0, pred1;
    double v0 = boom_speed_run(0, &pred0), v1 = boom_speed_run(1000, &pred1);
    print_message("boom speed %.4f (orifice law %.4f); with a 1000 kg tree %.4f (%.4f) m/s\n", v0,
                  pred0, v1, pred1);
    assert_close_rel(v0, pred0, 0.03, 1e-3);
    assert_close_rel(v1, pred1, 0.03, 1e-3);
    /* A heavy tree really slows the boom. */
    assert_true(v1 < 0.97 * v0);
}

/* Pump flow limit with flow sharing: boom and stick spools fully open
 * together ask for more than the pump's 300 L/min; each then moves slower
 * than alone, and the supply draw — cap areas × mean piston speeds (both
 * pistons extending; the oil's compression is small over 0.4 s) — equals the
 * pump's flow. */
static double piston_speeds(const fs_fw_params *p, double ub, double us, double v[2])
{
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_obs o;
    fs_fw_state_init(p, &st);
    fs_fw_command_neutral(p, &c);
    c.axis[1] = ub, c.axis[2] = us;
    /* mean speeds over 0.4–0.8 s, past the start transient, inside the strokes */
    double x0[2] = {0, 0};
    for (int k = 0; k < 800; k++) {
        if (k == 400) {
            fs_fw_observe(p, &st, &o);
            x0[0] = o.piston[0], x0[1] = o.piston[1];
        }
        fs_fw_step(p, &st, &c, 1e-3);
    }
    assert_int_equal(st.fault, 0);
    fs_fw_observe(p, &st, &o);
    for (int i = 0; i < 2; i++) {
        v[i] = (o.piston[i] - x0[i]) / 0.4;
        assert_true(o.piston[i] < (i ? p->xs_max : p->xb_max) - 0.01); /* not at a stop */
    }
    return 0;
}

static void hydraulic_pump_flow_sharing(void **s)
{
    (void)s;
    fs_fw_params p = hydraulic(FS_FW_5DOF, 0);
    double vb[2], vs[2], vt[2];
    piston_speeds(&p, 1.0, 0.0, vb);
    piston_speeds(&p, 0.0, 1.0, vs);
    piston_speeds(&p, 1.0, 1.0, vt);
    double aab, abb, aas, abs_;
    fs_fw_hyd_areas(&p, 1, &aab, &abb);
    fs_fw_hyd_areas(&p, 2, &aas, &abs_);
    const double demand = aab * vb[0] + aas * vs[1];
    print_message("alone: boom %.4f, stick %.4f m/s (%.0f L/min); together %.4f, %.4f m/s\n", vb[0],
                  vs[1], demand * 6e4, vt[0], vt[1]);
    assert_true(demand > 1.1 * p.pump_flow_max); /* the case the limit is for */
    assert_true(vt[0] < 0.95 * vb[0] && vt[1] < 0.95 * vs[1]);
    assert_close_rel(aab * vt[0] + aas * vt[1], p.pump_flow_max, 0.03, 0);
    /* Without a limit the pair draws far more: the limit is what slowed them
     * (the boom's own load changes a little with the stick's motion). */
    const double pump = p.pump_flow_max;
    p.pump_flow_max = 0.0;
    piston_speeds(&p, 1.0, 1.0, vt);
    assert_true(aab * vt[0] + aas * vt[1] > 1.3 * pump);
}

static void hydraulic_relief_limits_pressure(void **s)
{
    (void)s;
    /* Drive the boom into its upper end stop: the cap side may not exceed the
     * supply pressure by more than the relief override. */
    fs_fw_params p = hydraulic(FS_FW_5DOF, 0);
    p.q0[1] = 80 * D2R;
    char err[128];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    c.axis[1] = 1.0;
    double pmax = 0;
    for (int k = 0; k < 3000; k++) {
        fs_fw_step(&p, &st, &c, 1e-3);
        pmax = fmax(pmax, fmax(st.pr[2], st.pr[3]));
    }
    fs_fw_obs o;
    fs_fw_observe(&p, &st, &o);
    assert_true(o.piston[0] <= p.xb_max + 0.01);
    assert_true(pmax < 1.05 * p.p_supply);
}

/* The default sub-step is converged: a 4x finer one changes a 1.5 s boom
 * raise with swing by well under a millimetre. Also on the 8-dof machine. */
static void hydraulic_substep_converged(void **s)
{
    (void)s;
    double piston[2][2], q1[2];
    for (int r = 0; r < 2; r++) {
        fs_fw_params p = hydraulic(FS_FW_8DOF, 500);
        p.hyd_substep = r ? 2.5e-4 : 1e-3;
        char err[128];
        assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
        fs_fw_state st;
        fs_fw_command c;
        fs_fw_state_init(&p, &st);
        fs_fw_command_neutral(&p, &c);
        c.axis[0] = 0.5, c.axis[1] = 1.0, c.axis[2] = -0.7;
        for (int k = 0; k < 1500; k++)
            fs_fw_step(&p, &st, &c, 1e-3);
        assert_int_equal(st.fault, 0);
        fs_fw_obs o;
        fs_fw_observe(&p, &st, &o);
        piston[r][0] = o.piston[0], piston[r][1] = o.piston[1], q1[r] = o.q[0];
    }
    assert_true(fabs(piston[0][0] - piston[1][0]) < 1e-4);
    assert_true(fabs(piston[0][1] - piston[1][1]) < 1e-4);
    assert_true(fabs(q1[0] - q1[1]) < 1e-4);
    assert_true(piston[0][0] > 1.75); /* the boom did rise */
}

static void hydraulic_holds_load_8dof(void **s)
{
    (void)s;
    /* On tires: the base starts in equilibrium and the closed valves hold
     * the arm (pin and head hang, so nothing excites the base). */
    fs_fw_params p = hydraulic(FS_FW_8DOF, 800);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    fs_fw_obs o0, o1;
    fs_fw_observe(&p, &st, &o0);
    for (int k = 0; k < 3000; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_observe(&p, &st, &o1);
    for (int i = 0; i < 2; i++)
        assert_close_abs(o1.piston[i], o0.piston[i], 0.5e-3);
    for (int i = 0; i < 3; i++)
        assert_close_abs(o1.base[i], o0.base[i], 1e-4);
}

static void deterministic_runs(void **s)
{
    (void)s;
    const fs_fw_control modes[2] = {FS_FW_CTRL_HYDRAULIC, FS_FW_CTRL_JOYSTICK};
    for (int mi = 0; mi < 2; mi++) {
        fs_fw_params p = hydraulic(FS_FW_8DOF, 500);
        p.control = modes[mi];
        char err[128];
        assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
        fs_fw_state a, b;
        fs_fw_command c;
        fs_fw_state_init(&p, &a);
        fs_fw_state_init(&p, &b);
        fs_fw_command_neutral(&p, &c);
        for (int k = 0; k < 400; k++) {
            c.axis[0] = sin(0.01 * k), c.axis[1] = 0.5, c.axis[2] = -0.3;
            fs_fw_step(&p, &a, &c, 1e-3);
            fs_fw_step(&p, &b, &c, 1e-3);
        }
        assert_memory_equal(&a, &b, sizeof a);
        assert_true(a.q[3] != 0.0); /* something moved */
        /* A copied state continues identically (memcpy-able). */
        fs_fw_state cpy;
        memcpy(&cpy, &a, sizeof a);
        fs_fw_step(&p, &a, &c, 1e-3);
        fs_fw_step(&p, &cpy, &c, 1e-3);
        assert_memory_equal(&a, &cpy, sizeof a);
    }
}

/* --- joystick ------------------------------------------------------------ */

static void joystick_joint_mode(void **s)
{
    (void)s;
    fs_fw_params p = hydraulic(FS_FW_5DOF, 0);
    p.control = FS_FW_CTRL_JOYSTICK;
    char err[128];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    c.axis[0] = 1.0, c.axis[2] = -0.5;
    const double q1 = st.qs[0], q3 = st.qs[2];
    for (int k = 0; k < 1000; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    assert_close_abs(st.qs[0], q1 + p.rate_max[0] * 1.0, 1e-9);
    assert_close_abs(st.qs[2], q3 - 0.5 * p.rate_max[2] * 1.0, 1e-9);
    /* Axis values beyond ±1 and NaN are clamped / ignored. */
    c.axis[0] = 7.0, c.axis[1] = NAN, c.axis[2] = 0.0;
    double b = st.qs[1], a = st.qs[0];
    fs_fw_step(&p, &st, &c, 1e-3);
    assert_close_abs(st.qs[0], a + p.rate_max[0] * 1e-3, 1e-12);
    assert_close_abs(st.qs[1], b, 0);
    /* Hold the swing axis: the set-point stops at the swing limit. */
    c.axis[0] = 1.0;
    for (int k = 0; k < 10000; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    assert_close_abs(st.qs[0], p.q1_max, 1e-12);
    assert_true(st.limit_flags & 1u);
    assert_close_abs(st.qs_rate[0], 0.0, 0);
    /* The arm follows the set-point (PD + feed-forward). */
    c.axis[0] = 0.0;
    for (int k = 0; k < 8000; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    assert_close_abs(st.q[0], p.q1_max, 0.2 * D2R);
    assert_int_equal(st.fault, 0);
}

static void joystick_cartesian_mode(void **s)
{
    (void)s;
    fs_fw_params p = hydraulic(FS_FW_5DOF, 0);
    p.control = FS_FW_CTRL_JOYSTICK;
    char err[128];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    c.cartesian = 1;
    c.axis[2] = 0.2; /* tip straight up at 0.2 tip_speed_max */
    double x0[3], x1[3];
    fs_fw_tip_position(&p, st.qs, x0);
    for (int k = 0; k < 500; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_tip_position(&p, st.qs, x1);
    const double dz = 0.2 * p.tip_speed_max * 0.5;
    assert_close_abs(x1[2] - x0[2], dz, 1e-3 * dz);
    assert_close_abs(x1[0], x0[0], 1e-3);
    assert_close_abs(x1[1], x0[1], 1e-6);
}

/* --- observation and the 6-dof variant ---------------------------------- */

static void observation_matches_kinematics(void **s)
{
    (void)s;
    fs_fw_params p = hydraulic(FS_FW_5DOF, 0);
    p.control = FS_FW_CTRL_JOYSTICK;
    char err[128];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    c.axis[0] = 0.6, c.axis[1] = 0.3, c.axis[2] = 0.8;
    for (int k = 0; k < 700; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_obs o;
    fs_fw_observe(&p, &st, &o);
    double tip[3], g6[3], J[9], v[3];
    fs_fw_tip_position(&p, st.q, tip);
    fs_fw_grapple_position(&p, st.q, g6);
    for (int k = 0; k < 3; k++) {
        assert_close_abs(o.tip[k], tip[k], 1e-12);
        assert_close_abs(o.grapple[k], g6[k], 1e-12);
        assert_close_abs(o.frames[3 * 6 + k], g6[k], 1e-12);
    }
    fs_fw_tip_jacobian(&p, st.q, J);
    fs_m3_mulv(v, J, st.qd);
    assert_close_abs(o.tip_speed, fs_v3_norm(v), 1e-12);
    assert_true(o.tip_speed > 0.01);
    fs_fw_piston b = fs_fw_boom_piston(&p, st.q[1]), k3 = fs_fw_stick_piston(&p, st.q[2]);
    assert_close_abs(o.piston[0], b.x, 1e-12);
    assert_close_abs(o.piston[1], k3.x, 1e-12);
    assert_close_abs(o.piston_rate[1], k3.dxdq * st.qd[2], 1e-12);
    /* Spec thesis Eq. 5.49–5.50, 5.80–5.88, docs/models.md F4: Δp = f/A, Q = A ẋ, P = τ q̇ for the
     * boom. */
    assert_close_rel(o.dp[1], o.tau[1] / b.dxdq / p.area_b, 1e-12, 1);
    assert_close_rel(o.flow[1], p.area_b * b.dxdq * st.qd[1], 1e-12, 1e-9);
    assert_close_rel(o.power[1], o.tau[1] * st.qd[1], 1e-12, 1e-9);
}

/* The published valve drop with check valves and the 10 % line-loss
 * derating, by hand in the thesis's units and order: Sec 5.3 derates the
 * drops of Eq. 5.83–5.85 (P_op − |Δp|) by 10 %, the two check valves in
 * series (Sec 5.3.1) then take 2 (Q/k)² [bar, Q in L/min]. The same number
 * as the sizing's fs_valve_dp (one formula for both). */
static void observation_valve_drop_derated(void **s)
{
    (void)s;
    fs_fw_params p = hydraulic(FS_FW_5DOF, 0);
    p.control = FS_FW_CTRL_JOYSTICK;
    p.check_valves = 1;
    p.line_derate = 0.1;
    char err[128];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    c.axis[0] = 0.6, c.axis[1] = 0.3, c.axis[2] = 0.8;
    for (int k = 0; k < 700; k++)
        fs_fw_step(&p, &st, &c, 1e-3);
    fs_fw_obs o;
    fs_fw_observe(&p, &st, &o);
    for (int i = 0; i < 3; i++) {
        const double q_lpm = o.flow[i] * 60.0 * 1000.0, pop_bar = p.p_supply / 1e5;
        const double dp_bar = fabs(o.dp[i]) / 1e5;
        const double check_bar = 2.0 * (q_lpm / p.k_check) * (q_lpm / p.k_check);
        const double by_hand = (0.9 * (pop_bar - dp_bar) - check_bar) * 1e5;
        assert_true(check_bar > 0.01); /* the check valves' share is in play */
        assert_close_rel(o.valve_dp[i], by_hand, 1e-12, 1e-3);
    }
}

static void six_dof_setpoint_settles(void **s)
{
    (void)s;
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = FS_FW_6DOF, p.control = FS_FW_CTRL_SETPOINT, p.limits = 0;
    p.tip_load = 1290; /* pin + head lumped at the stick tip */
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state st;
    fs_fw_command c;
    fs_fw_state_init(&p, &st);
    fs_fw_command_neutral(&p, &c);
    for (int k = 0; k < 2000; k++)
        fs_fw_step(&p, &st, &c, 0.01);
    assert_int_equal(st.fault, 0);
    /* Near the set-point with the small base-induced error of T20, base at
     * rest near its equilibrium (about −0.104 m). */
    for (int i = 0; i < 3; i++)
        assert_close_abs(st.q[3 + i], p.qd[i], 0.5 * D2R);
    assert_close_abs(st.q[0], -0.104, 2e-3);
    for (int i = 0; i < 6; i++)
        assert_close_abs(st.qd[i], 0.0, 1e-3);
}

/* Hostile commands in every mode and variant: out-of-range, huge and
 * non-finite values never crash the model or make its state non-finite; at
 * worst the state freezes with the fault flag set. */
static void hostile_commands(void **s)
{
    (void)s;
    uint64_t seed = 99;
    const double bad[] = {NAN, INFINITY, -INFINITY, 1e300, -1e300, 1e9, 0.0, 7.0};
    const int nbad = (int)(sizeof bad / sizeof bad[0]);
    for (int v = 0; v < 4; v++)
        for (int ctl = 0; ctl < 4; ctl++) {
            const fs_fw_variant vs[4] = {FS_FW_3DOF, FS_FW_5DOF, FS_FW_6DOF, FS_FW_8DOF};
            fs_fw_params p = make(vs[v], FS_FW_BASE_EXACT, (fs_fw_control)ctl);
            fs_fw_state st;
            fs_fw_command c;
            fs_fw_state_init(&p, &st);
            fs_fw_command_neutral(&p, &c);
            for (int k = 0; k < 60; k++) {
                for (int i = 0; i < 3; i++) {
                    c.axis[i] = bad[(int)((urand(&seed) + 1) * 0.5 * nbad) % nbad];
                    c.setpoint[i] = bad[(int)((urand(&seed) + 1) * 0.5 * nbad) % nbad];
                    c.torque[i] = bad[(int)((urand(&seed) + 1) * 0.5 * nbad) % nbad];
                }
                c.tree_mass = bad[(int)((urand(&seed) + 1) * 0.5 * nbad) % nbad];
                c.cartesian = k & 1;
                fs_fw_step(&p, &st, &c, k == 30 ? NAN : 1e-3);
                for (int i = 0; i < p.n; i++)
                    assert_true(isfinite(st.q[i]) && isfinite(st.qd[i]));
                fs_fw_obs o;
                fs_fw_observe(&p, &st, &o);
                assert_true(o.tree_mass >= 0.0 && o.tree_mass <= 1e4);
            }
            /* A reset (a new counter value) restarts cleanly. */
            fs_fw_command_neutral(&p, &c);
            c.reset = st.last_reset + 1;
            fs_fw_step(&p, &st, &c, 1e-3);
            assert_int_equal(st.fault, 0);
        }
}

/* --- params, interface --------------------------------------------------- */

static void params_validation(void **s)
{
    (void)s;
    fs_fw_params p;
    char err[160];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    assert_int_equal(fs_fw_params_set(&p, "variant", 0, "5dof", err, sizeof err), 0);
    assert_int_equal(p.variant, FS_FW_5DOF);
    assert_int_equal(fs_fw_params_set(&p, "variant", 0, "7dof", err, sizeof err), -1);
    assert_non_null(strstr(err, "7dof"));
    assert_int_equal(fs_fw_params_set(&p, "nope", 1, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "nope"));
    assert_int_equal(fs_fw_params_set(&p, "m[2]", NAN, NULL, err, sizeof err), -1);
    assert_int_equal(fs_fw_params_set(&p, "m[9]", 1, NULL, err, sizeof err), -1);
    assert_int_equal(fs_fw_params_set(&p, "m[2]", 553, NULL, err, sizeof err), 0);
    assert_close_abs(p.m[2], 553, 0);
    assert_int_equal(fs_fw_params_set(&p, "k_z", -5, NULL, err, sizeof err), -1);
    assert_int_equal(fs_fw_params_set(&p, "limits", 0.5, NULL, err, sizeof err), -1);
    assert_int_equal(fs_fw_params_set(&p, "com[4]", 0.2, NULL, err, sizeof err), 0);
    assert_close_abs(p.com[1][1], 0.2, 0);
    double v;
    assert_int_equal(fs_fw_params_get(&p, "m[2]", &v), 0);
    assert_close_abs(v, 553, 0);
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    p.xs_min = 3.0;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), -1);
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.g = INFINITY;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), -1);
    assert_non_null(strstr(err, "\"g\""));
}

static void interface_tables(void **s)
{
    (void)s;
    const fs_model *m = &fs_forwarder_model;
    assert_string_equal(m->name, "forwarder");
    assert_true(m->state_size < 4096);
    for (unsigned i = 0; i < m->n_obs_fields; i++) {
        const fs_field *f = &m->obs_fields[i];
        size_t w = f->type == FS_FIELD_F64 ? 8 : 4;
        assert_true(f->offset + w * f->count <= m->obs_size);
    }
    for (unsigned i = 0; i < m->n_command_fields; i++) {
        const fs_field *f = &m->command_fields[i];
        size_t w = f->type == FS_FIELD_F64 ? 8 : 4;
        assert_true(f->offset + w * f->count <= m->command_size);
    }
    /* Through the generic interface: defaults, a step, reset by counter. */
    fs_fw_params p;
    fs_fw_state st, st0;
    fs_fw_command c;
    char err[128];
    m->params_default(&p);
    assert_int_equal(m->params_set(&p, "control", 0, "setpoint", err, sizeof err), 0);
    assert_int_equal(m->params_finalize(&p, err, sizeof err), 0);
    m->state_init(&p, &st);
    memcpy(&st0, &st, sizeof st);
    m->command_neutral(&p, &c);
    for (int k = 0; k < 100; k++)
        m->step(&p, &st, &c, 1e-3);
    assert_true(st.q[3] != st0.q[3]);
    c.reset++;
    m->step(&p, &st, &c, 1e-3);
    assert_int_equal(st.steps, 1);
    fs_fw_obs o;
    m->observe(&p, &st, &o);
    assert_int_equal(o.variant, 8);
    assert_true(isfinite(o.energy));
    /* Observation: tip = FK of the arm on the base. Grapple 2.24 m below the
     * tip with the pendulum hanging on a nearly level base. */
    assert_close_abs(o.grapple[2] - o.tip[2], -2.24, 0.1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(inverse_forward_identity),
        cmocka_unit_test(mass_matrix_spd),
        cmocka_unit_test(compiled_shapes_bit_identical),
        cmocka_unit_test(cached_mechanism_bit_identical),
        cmocka_unit_test(anchored_trig_matches_libm),
        cmocka_unit_test(hydraulic_holds_load),
        cmocka_unit_test(hydraulic_flow_limited_speed),
        cmocka_unit_test(hydraulic_pump_flow_sharing),
        cmocka_unit_test(hydraulic_relief_limits_pressure),
        cmocka_unit_test(hydraulic_substep_converged),
        cmocka_unit_test(hydraulic_holds_load_8dof),
        cmocka_unit_test(deterministic_runs),
        cmocka_unit_test(joystick_joint_mode),
        cmocka_unit_test(joystick_cartesian_mode),
        cmocka_unit_test(observation_matches_kinematics),
        cmocka_unit_test(observation_valve_drop_derated),
        cmocka_unit_test(six_dof_setpoint_settles),
        cmocka_unit_test(hostile_commands),
        cmocka_unit_test(params_validation),
        cmocka_unit_test(interface_tables),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
