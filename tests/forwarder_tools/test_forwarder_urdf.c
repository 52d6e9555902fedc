/* The exported URDF, loaded by an independent rigid-body engine (MuJoCo),
 * must describe the same machine: its mass matrix, bias forces and forward
 * dynamics at random states equal the model's, its inverse dynamics
 * reproduce the reference values R3b (5-dof) and R3c (3-dof, 1500 kg lumped,
 * base rolled 20°), and its joint ranges are the cylinder-implied limits.
 * MuJoCo agrees to ~1e-10 relative (it diagonalises each inertia tensor
 * iteratively and stores principal axes); the tolerances are 1e-9 of the
 * largest entry for M, 1e-7 of the largest entry for the bias forces and
 * accelerations, 1e-8 relative for the reference values — any convention
 * error (a sign, a frame, a transposed tensor) shows up at O(1). */
#include "fs_test.h"
#include "forwarder_export.h"
#include "mujoco_bench.h"
#include "urdf.h"
#include "core/linalg.h"
#include "forwarder/cylinders.h"

#include <stdlib.h>
#include <string.h>

static const double MIN_INERTIA = 1e-9; /* MuJoCo rejects the pin's Ixx = 0 */

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static fs_mj *load(const fs_fw_params *p, int n_arm, double load_kg)
{
    char *urdf = fs_fw_urdf_string(p, n_arm, load_kg, MIN_INERTIA);
    assert_non_null(urdf);
    char err[1200];
    fs_mj *mj = fs_mj_load_urdf(urdf, err, sizeof err);
    if (!mj)
        fail_msg("%s", err);
    free(urdf);
    assert_int_equal(fs_mj_nv(mj), n_arm);
    return mj;
}

/* tau = M qdd + bias, from MuJoCo's own M and qfrc_bias. */
static void mj_inverse(fs_mj *mj, int n, const double *q, const double *qd, const double *qdd,
                       double *tau)
{
    double M[25], b[5];
    fs_mj_dynamics(mj, q, qd, M, b);
    for (int i = 0; i < n; i++) {
        tau[i] = b[i];
        for (int j = 0; j < n; j++)
            tau[i] += M[i * n + j] * qdd[j];
    }
}

static void compare_at_random_states(const fs_fw_params *p, int n, double load_kg)
{
    fs_mj *mj = load(p, n, load_kg);
    fs_fw_mech m;
    fs_fw_export_mech(p, n, load_kg, &m);
    unsigned seed = 12345u + (unsigned)n;
    for (int trial = 0; trial < 20; trial++) {
        double q[5], qd[5], tau[5], Mm[25], Mj[25], hm[5], hj[5], am[5], aj[5];
        for (int i = 0; i < n; i++) {
            q[i] = 1.5 * urand(&seed);
            qd[i] = urand(&seed);
            tau[i] = 5e4 * urand(&seed);
        }
        fs_fw_mass_matrix(&m, q, 0, Mm);
        fs_fw_ne(&m, q, qd, NULL, m.g, hm); /* V + G without friction */
        fs_mj_dynamics(mj, q, qd, Mj, hj);
        double scale = 0;
        for (int i = 0; i < n * n; i++)
            scale = fmax(scale, fabs(Mm[i]));
        for (int i = 0; i < n * n; i++)
            assert_close_abs(Mj[i], Mm[i], 1e-9 * scale);
        double hmax = 0;
        for (int i = 0; i < n; i++)
            hmax = fmax(hmax, fabs(hm[i]));
        for (int i = 0; i < n; i++)
            assert_close_abs(hj[i], hm[i], 1e-7 * hmax);
        /* forward dynamics, without joint friction on either side */
        double fr[5];
        for (int i = 0; i < n; i++)
            fr[i] = tau[i];
        fs_fw_mech mf = m;
        for (int i = 0; i < 5; i++)
            mf.bj[i] = 0;
        assert_int_equal(fs_fw_forward_dynamics(&mf, q, qd, fr, am), 0);
        fs_mj_accel(mj, q, qd, tau, aj);
        double amax = 0;
        for (int i = 0; i < n; i++)
            amax = fmax(amax, fabs(am[i]));
        for (int i = 0; i < n; i++)
            assert_close_abs(aj[i], am[i], 1e-7 * amax);
    }
    fs_mj_free(mj);
}

static void test_5dof_level(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.limits = 0; /* random states may leave the strokes: no limit constraints */
    compare_at_random_states(&p, 5, 0.0);
    compare_at_random_states(&p, 5, 545.0); /* a tree at frame 6 */
}

static void test_3dof_tilted_loaded(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.limits = 0;
    p.tilt_roll = 20.0 * M_PI / 180.0;
    p.tilt_pitch = -0.1;
    compare_at_random_states(&p, 3, 1500.0);
}

/* R3b and R3c of docs/models.md F7 computed by MuJoCo from the URDF alone. */
static void test_reference_values_via_mujoco(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.limits = 0;
    const double q[5] = {0.3, 0.2, -1.2, -0.5, 0.4}, qd[5] = {0.3, -0.2, 0.4, 0.5, -0.6},
                 qdd[5] = {0.2, -0.3, 0.4, -1.0, 0.7};
    const double r3b[5] = {31677.92654, 110654.36043, 28765.13486, -909.12490, 15898.59288};
    fs_mj *mj = load(&p, 5, 0.0);
    double tau[5];
    mj_inverse(mj, 5, q, qd, qdd, tau);
    for (int i = 0; i < 5; i++)
        assert_close_rel(tau[i], r3b[i], 1e-8, 1e3);
    fs_mj_free(mj);

    p.tilt_roll = 20.0 * M_PI / 180.0;
    const double r3c[3] = {63444.82184, 109145.10166, 35735.57155};
    mj = load(&p, 3, 1500.0);
    mj_inverse(mj, 3, q, qd, qdd, tau);
    for (int i = 0; i < 3; i++)
        assert_close_rel(tau[i], r3c[i], 1e-8, 1e3);
    fs_mj_free(mj);
}

/* 8-dof and 6-dof: the URDF with the base joints (z, pitch, roll) in MuJoCo
 * is the exact base mode of thesis Sec. 3.3, Eq. 3.53–3.72, App. B, docs/models.md F3 with qx/qy
 * swapped: M and the bias forces must equal the model's exact mode (raw M, NE with q̈ = 0), and with
 * MuJoCo's joint springs set to the tire stiffnesses, the accelerations
 * equal the model's forward dynamics under the tire forces. */
static void test_moving_base_exact_mode(void **st)
{
    (void)st;
    for (int n_arm = 3; n_arm <= 5; n_arm += 2) {
        fs_fw_params p;
        fs_fw_params_default(&p);
        p.variant = n_arm == 3 ? FS_FW_6DOF : FS_FW_8DOF;
        p.base_mode = FS_FW_BASE_EXACT;
        p.limits = 0;
        char err[1200];
        assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
        char *urdf = fs_fw_urdf_string_moving_base(&p, n_arm, 0.0, MIN_INERTIA);
        assert_non_null(urdf);
        fs_mj *mj = fs_mj_load_urdf(urdf, err, sizeof err);
        if (!mj)
            fail_msg("%s", err);
        free(urdf);
        const int n = n_arm + 3;
        assert_int_equal(fs_mj_nv(mj), n);
        const double k[3] = {p.k_z, p.k_pitch, p.k_roll}, b[3] = {p.b_z, p.b_pitch, p.b_roll};
        for (int j = 0; j < 3; j++)
            fs_mj_set_joint_spring(mj, j, k[j], b[j], 0.0);
        fs_fw_mech m;
        fs_fw_mech_build(&p, 0.0, &m);
        for (int i = 0; i < 5; i++)
            m.bj[i] = 0; /* MuJoCo has no joint friction here */
        /* model order (z, qx, qy, arm) ↔ MuJoCo order (z, qy, qx, arm) */
        int perm[8];
        for (int i = 0; i < n; i++)
            perm[i] = i;
        perm[1] = 2, perm[2] = 1;
        unsigned seed = 99;
        for (int trial = 0; trial < 10; trial++) {
            double q[8], qd[8], qj[8], qdj[8];
            for (int i = 0; i < n; i++) {
                q[i] = (i < 3 ? 0.1 : 1.2) * urand(&seed);
                qd[i] = (i < 3 ? 0.2 : 0.8) * urand(&seed);
            }
            for (int i = 0; i < n; i++)
                qj[perm[i]] = q[i], qdj[perm[i]] = qd[i];
            double Mm[64], Mj[64], hm[8], hj[8];
            fs_fw_mass_matrix(&m, q, 0, Mm);
            fs_fw_ne(&m, q, qd, NULL, m.g, hm);
            fs_mj_dynamics(mj, qj, qdj, Mj, hj);
            double sm = 0, sh = 0;
            for (int i = 0; i < n * n; i++)
                sm = fmax(sm, fabs(Mm[i]));
            for (int i = 0; i < n; i++)
                sh = fmax(sh, fabs(hm[i]));
            for (int i = 0; i < n; i++) {
                assert_close_abs(hj[perm[i]], hm[i], 1e-7 * sh);
                for (int j = 0; j < n; j++)
                    assert_close_abs(Mj[perm[i] * n + perm[j]], Mm[i * n + j], 1e-9 * sm);
            }
            double T[8] = {0}, am[8], aj[8], zero[8] = {0};
            fs_fw_tire_forces(&p, q, qd, T);
            assert_int_equal(fs_fw_forward_dynamics(&m, q, qd, T, am), 0);
            fs_mj_accel(mj, qj, qdj, zero, aj);
            double sa = 0;
            for (int i = 0; i < n; i++)
                sa = fmax(sa, fabs(am[i]));
            for (int i = 0; i < n; i++)
                assert_close_abs(aj[perm[i]], am[i], 1e-7 * sa);
        }
        fs_mj_free(mj);
    }
}

/* With limits on, MuJoCo sees the cylinder-implied joint ranges. */
static void test_limits_exported(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.limits = 1;
    fs_mj *mj = load(&p, 3, 0.0);
    fs_cylinder b = fs_cylinder_boom_default(p.delta), s = fs_cylinder_stick_default();
    const double lo[3] = {p.q1_min, fs_cylinder_q_min(&b), fs_cylinder_q_min(&s)};
    const double hi[3] = {p.q1_max, fs_cylinder_q_max(&b), fs_cylinder_q_max(&s)};
    for (int j = 0; j < 3; j++) {
        double l, h;
        assert_int_equal(fs_mj_joint_range(mj, j, &l, &h), 1);
        assert_close_abs(l, lo[j], 1e-12);
        assert_close_abs(h, hi[j], 1e-12);
    }
    fs_mj_free(mj);
}

/* The rpy helper against rotation matrices it must invert. */
static void test_rpy_round_trip(void **st)
{
    (void)st;
    unsigned s = 7;
    for (int k = 0; k < 50; k++) {
        double a = M_PI * urand(&s), b = 0.5 * M_PI * urand(&s), c = M_PI * urand(&s);
        if (k == 0)
            b = M_PI / 2; /* gimbal lock */
        double rx[9], ry[9], rz[9], t[9], r[9], rpy[3], back[9];
        fs_rot_x(rx, a), fs_rot_y(ry, b), fs_rot_z(rz, c);
        fs_m3_mul(t, ry, rx);
        fs_m3_mul(r, rz, t);
        fs_urdf_rpy(r, rpy);
        fs_rot_x(rx, rpy[0]), fs_rot_y(ry, rpy[1]), fs_rot_z(rz, rpy[2]);
        fs_m3_mul(t, ry, rx);
        fs_m3_mul(back, rz, t);
        for (int i = 0; i < 9; i++)
            assert_close_abs(back[i], r[i], 1e-12);
    }
}

/* MuJoCo refuses a URDF with a broken structure; the loader says why. */
static void test_bad_urdf(void **st)
{
    (void)st;
    char err[1200] = "";
    fs_mj *mj = fs_mj_load_urdf("<robot name=\"x\"><joint name=\"j\" type=\"revolute\"/></robot>",
                                err, sizeof err);
    assert_null(mj);
    assert_true(strlen(err) > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_5dof_level),
        cmocka_unit_test(test_3dof_tilted_loaded),
        cmocka_unit_test(test_reference_values_via_mujoco),
        cmocka_unit_test(test_moving_base_exact_mode),
        cmocka_unit_test(test_limits_exported),
        cmocka_unit_test(test_rpy_round_trip),
        cmocka_unit_test(test_bad_urdf),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
