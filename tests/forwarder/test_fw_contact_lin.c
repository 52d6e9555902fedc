/* test_fw_contact_lin.c — the wheel contacts linearised about a pose
 * (fw_contact_lin.h) against fw_contact.c's evaluation at the pose itself:
 * at the pose of the linearisation they must agree to round-off, and away
 * from it the deflections' difference must be second order in the offset
 * (halving the offset quarters it), on level ground and on a slope. */
#include "fs_test.h"

#include <string.h>

#include "forwarder/forwarder.h"
#include "forwarder/fw_contact_lin.h"

/* The default 8-dof machine at its start pose, rocked and bouncing: all
 * four wheels loaded, the bogies off their stop. */
static void setup(int slope, fs_fw_params *p, double *q, double *qd)
{
    char err[256];
    fs_fw_params_default(p);
    if (slope) {
        p->terrain.kind = FS_FW_GROUND_PLANE;
        p->terrain.slope = 0.12;
        p->terrain.heading = 0.7;
    }
    assert_int_equal(fs_fw_params_finalize(p, err, sizeof err), 0);
    fs_fw_state s;
    fs_fw_state_init(p, &s);
    memcpy(q, s.q, sizeof s.q);
    q[0] -= 0.004, q[1] += 0.006, q[2] -= 0.004;
    for (int i = 0; i < p->n; i++)
        qd[i] = 0.0;
    qd[0] = 0.03, qd[1] = -0.05, qd[2] = 0.04;
}

/* fw_contact.c's wheels at (q, q̇) itself (full) and the linearisation's
 * about its pose (lin): the largest difference of the deflections [m] in
 * *dpen, and of the base-row forces relative to each row's size in *dT. */
static void difference(const fs_fw_params *p, const fs_fw_contact_lin *l, const double *q,
                       const double *qd, double *dpen, double *dT)
{
    const fs_fw_mech *m = &p->mech;
    double Tf[FS_FW_NMAX], Tl[FS_FW_NMAX] = {0};
    fs_fw_contact cf, cl;
    fs_fw_ground_generalized_tools(p, m, q, qd, 0, Tf, &cf);
    fs_fw_contact_lin_forces(p, l, q, qd, Tl, &cl);
    *dpen = *dT = 0.0;
    for (int i = 0; i < FS_FW_NWHEELS; i++) {
        assert_true(cf.wheel_load[i] > 1e3); /* every wheel on the ground */
        *dpen = fmax(*dpen, fabs(cf.wheel_pen[i] - cl.wheel_pen[i]));
    }
    assert_false(cf.bogie_stop);
    assert_false(cl.bogie_stop);
    for (int i = 0; i < 3; i++)
        *dT = fmax(*dT, fabs(Tf[i] - Tl[i]) / (fabs(Tf[i]) + 1.0));
}

/* The deflections — what the stiff springs see — are second order in the
 * offset from the linearisation's pose. The forces are first order: their
 * lever arms and the rates' Jacobian are held at that pose, as M is; the
 * stages' symmetric weights cancel that first-order part over a step, which
 * test_fw_integrator checks (budgets and the h² order). */
static void check(int slope)
{
    fs_fw_params p;
    double q0[FS_FW_NMAX], qd[FS_FW_NMAX];
    setup(slope, &p, q0, qd);
    fs_fw_frames f;
    fs_fw_frames_libm(&p.mech, q0, NULL, FS_FW_FRAMES_BASE, &f);
    fs_fw_contact_lin l;
    fs_fw_contact_linearise(&p, &p.mech, &f, q0, &l);
    double p0, t0;
    difference(&p, &l, q0, qd, &p0, &t0);
    /* An offset of e along (z, roll, pitch) = e (0.01 m, 1 rad, −0.7 rad),
     * e = 1e-3 and 5e-4: 10 to 20 times a step's h q̇ at these rates. */
    const double dir[3] = {0.01, 1.0, -0.7};
    double dp[2], dt[2];
    for (int k = 0; k < 2; k++) {
        const double e = k ? 5e-4 : 1e-3;
        double q[FS_FW_NMAX];
        memcpy(q, q0, sizeof q);
        for (int i = 0; i < 3; i++)
            q[i] += e * dir[i];
        difference(&p, &l, q, qd, &dp[k], &dt[k]);
    }
    print_message("%s: at q0 %.2g m, %.2g; deflections e = 1e-3 %.3g m, 5e-4 %.3g m (ratio %.2f); "
                  "forces %.3g, %.3g (ratio %.2f)\n",
                  slope ? "slope" : "level", p0, t0, dp[0], dp[1], dp[0] / dp[1], dt[0], dt[1],
                  dt[0] / dt[1]);
    assert_true(p0 < 1e-15 && t0 < 1e-12);
    assert_true(dp[0] < 1e-5 && dp[0] > 1e-10);
    assert_true(dp[0] / dp[1] > 3.5 && dp[0] / dp[1] < 4.5);
    assert_true(dt[0] / dt[1] > 1.7 && dt[0] / dt[1] < 2.3);
}

static void level_ground(void **s)
{
    (void)s;
    check(0);
}

static void slope(void **s)
{
    (void)s;
    check(1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(level_ground),
        cmocka_unit_test(slope),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
