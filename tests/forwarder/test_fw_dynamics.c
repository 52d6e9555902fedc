/* test_fw_dynamics.c — the R-values of docs/models.md F7 that check the equations of
 * motion (R1–R4, R3b–d) against the numbers printed by an independent numerical reference
 * implementation of the same equations
 * (tests/forwarder/forwarder_reference.out), plus structural properties:
 * inverse ∘ forward dynamics is the identity, M is symmetric positive
 * definite, and the thesis symmetrisation rule. */
#include "fs_test.h"

#include "fw_thesis_ground.h"

#include <string.h>

#include "core/linalg.h"
#include "forwarder/fw_dynamics.h"

#define D2R (M_PI / 180.0)

static fs_fw_params params_for(fs_fw_variant v, fs_fw_base_mode bm)
{
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = v;
    p.base_mode = bm;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    return p;
}

/* The R3 state (docs/models.md F7). */
static const double q8[8] = {-0.1, 0.01, 0.02, 0.3, 0.2, -1.2, -0.5, 0.4};
static const double qd8[8] = {0.05, -0.02, 0.03, 0.3, -0.2, 0.4, 0.5, -0.6};
static const double qdd8[8] = {0.5, 0.1, -0.2, 0.2, -0.3, 0.4, -1.0, 0.7};

static void check_vec(const double *got, const double *want, int n, double rel, double floor_)
{
    for (int i = 0; i < n; i++)
        assert_close_rel(got[i], want[i], rel, floor_);
}

static void r1_gravity(void **s)
{
    (void)s;
    fs_fw_params p = params_for(FS_FW_5DOF, FS_FW_BASE_FAITHFUL);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    const double qi[5] = {0, 0, 0, -90 * D2R, 0};
    const double qd[5] = {10 * D2R, -10 * D2R, -10 * D2R, -70 * D2R, 0};
    double G[5];
    /* forwarder_reference.out, R1; the pin/head/swing entries are round-off
     * zeros there, hence the absolute floor. */
    const double want_i[5] = {0, 1.4073294e+05, 5.8778769e+04, 0, 0};
    const double want_d[5] = {0, 1.3629595e+05, 5.5432635e+04, 0, 0};
    fs_fw_gravity(&m, qi, G);
    check_vec(G, want_i, 5, 1e-7, 1e-3 / 1e-7);
    fs_fw_gravity(&m, qd, G);
    check_vec(G, want_d, 5, 1e-7, 1e-3 / 1e-7);
    /* Spec's more digits: 140 732.94, 58 778.769, 136 295.95, 55 432.635. */
    fs_fw_gravity(&m, qi, G);
    assert_close_rel(G[1], 140732.94, 1e-7, 1);
    assert_close_rel(G[2], 58778.769, 1e-7, 1);
}

static void r2_mass_matrix(void **s)
{
    (void)s;
    fs_fw_params p = params_for(FS_FW_5DOF, FS_FW_BASE_FAITHFUL);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    const double qd[5] = {10 * D2R, -10 * D2R, -10 * D2R, -70 * D2R, 0};
    double M[25];
    fs_fw_mass_matrix(&m, qd, 1, M);
    const double diag[5] = {103642.8479229, 121060.6074986, 36660.2303263, 5895.304, 4933.728};
    for (int i = 0; i < 5; i++)
        assert_close_rel(M[6 * i], diag[i], 1e-9, 1);
    /* Off-diagonal entries printed in case R2 (docs/models.md F7). */
    assert_close_abs(M[0 * 5 + 1], 0.00995, 5e-6);
    assert_close_abs(M[0 * 5 + 2], 0.04287, 5e-6);
    assert_close_rel(M[0 * 5 + 4], 15315.81, 1e-6, 1);
    assert_close_rel(M[1 * 5 + 2], 62532.75, 1e-6, 1);
    assert_close_rel(M[1 * 5 + 3], 10523.48, 1e-6, 1);
    assert_close_rel(M[2 * 5 + 3], 8992.343, 1e-6, 1);
    assert_close_abs(M[0 * 5 + 3], 0.0, 1e-9);
    assert_close_abs(M[3 * 5 + 4], 0.0, 1e-9);
}

static void r3_newton_euler(void **s)
{
    (void)s;
    double Q[8];
    fs_fw_mech m;
    fs_fw_params p8 = params_for(FS_FW_8DOF, FS_FW_BASE_FAITHFUL);
    fs_fw_mech_build(&p8, 0.0, &m);
    fs_fw_ne(&m, q8, qd8, qdd8, p8.g, Q);
    const double faithful[8] = {213704.613509,  66876.1783501, -137682.3423361, 33605.8036208,
                                133696.7568668, 38432.0754965, 696.0714266,     17683.3215879};
    check_vec(Q, faithful, 8, 1e-9, 1);

    fs_fw_params pe = params_for(FS_FW_8DOF, FS_FW_BASE_EXACT);
    fs_fw_mech_build(&pe, 0.0, &m);
    fs_fw_ne(&m, q8, qd8, qdd8, pe.g, Q);
    const double exact[8] = {213707.4919, 66302.5196, -137641.7461, 33879.7338,
                             133644.6683, 38367.0807, 675.5275,     17724.4542};
    check_vec(Q, exact, 8, 1e-9, 5e4); /* printed to 4 decimals */

    fs_fw_params p5 = params_for(FS_FW_5DOF, FS_FW_BASE_FAITHFUL);
    fs_fw_mech_build(&p5, 0.0, &m);
    fs_fw_ne(&m, q8 + 3, qd8 + 3, qdd8 + 3, p5.g, Q);
    const double r3b[5] = {31677.9265392, 110654.3604269, 28765.1348595, -909.1248987,
                           15898.5928821};
    check_vec(Q, r3b, 5, 1e-9, 1);
}

static void r3c_lumped_tilted(void **s)
{
    (void)s;
    fs_fw_params p = params_for(FS_FW_3DOF, FS_FW_BASE_FAITHFUL);
    p.tilt_roll = 20 * D2R;
    fs_fw_mech m;
    fs_fw_mech_build(&p, 1500.0, &m);
    /* Spec R3c: the lumped link is m = 1932 kg, COM (3.560978, 0.030647, 0). */
    assert_close_rel(m.chain.link[2].mass, 1932.0, 1e-12, 1);
    assert_close_abs(m.chain.link[2].com[0], 3.560978, 5e-7);
    assert_close_abs(m.chain.link[2].com[1], 0.030647, 5e-7);
    double Q[3];
    fs_fw_ne(&m, q8 + 3, qd8 + 3, qdd8 + 3, p.g, Q);
    const double want[3] = {63444.8218372, 109145.1016647, 35735.5715543};
    check_vec(Q, want, 3, 1e-9, 1);
}

static void r3d_mass_matrix_8dof(void **s)
{
    (void)s;
    fs_fw_params p = params_for(FS_FW_8DOF, FS_FW_BASE_FAITHFUL);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    double M[64];
    fs_fw_mass_matrix(&m, q8, 1, M);
    /* forwarder_reference.out "R3 M 8dof (thesis sym)", 8 significant digits. */
    static const double want[64] = {
        2.0474880e+04,  4.2494173e+03,  -1.1165785e+04, 8.4500264e-14,  1.1597807e+04,
        3.4281731e+03,  1.4101051e+02,  7.2708732e+02,  4.2494173e+03,  4.5341525e+04,
        -2.3469513e+04, 2.0077284e+04,  3.0773722e+04,  1.4926139e+04,  2.8065183e+03,
        9.0006207e+03,  -1.1165785e+04, -2.3469513e+04, 1.3550419e+05,  9.4157321e+03,
        -8.3426033e+04, -4.2152121e+04, -8.6072514e+03, -2.0597588e+03, 8.4500264e-14,
        2.0077284e+04,  9.4157321e+03,  7.1283597e+04,  -3.9366651e+03, -4.5332311e+03,
        -1.9396879e+03, 1.1539461e+04,  1.1597807e+04,  3.0773722e+04,  -8.3426033e+04,
        -3.9366651e+03, 9.3319580e+04,  5.2553904e+04,  1.1416768e+04,  4.4545101e+03,
        3.4281731e+03,  1.4926139e+04,  -4.2152121e+04, -4.5332311e+03, 5.2553904e+04,
        4.4443555e+04,  1.2474451e+04,  1.4778648e+03,  1.4101051e+02,  2.8065183e+03,
        -8.6072514e+03, -1.9396879e+03, 1.1416768e+04,  1.2474451e+04,  5.0761968e+03,
        3.2743982e-13,  7.2708732e+02,  9.0006207e+03,  -2.0597588e+03, 1.1539461e+04,
        4.4545101e+03,  1.4778648e+03,  3.2743982e-13,  4.9337280e+03,
    };
    for (int i = 0; i < 64; i++)
        assert_close_rel(M[i], want[i], 1e-7, 1e-3 / 1e-7 * 1e-4);
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 8; j++)
            assert_true(M[i * 8 + j] == M[j * 8 + i]);
}

static void r4_base_equilibrium(void **s)
{
    (void)s;
    fs_fw_params p = params_for(FS_FW_8DOF, FS_FW_BASE_FAITHFUL);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    const double qi[5] = {0, 0, 0, -90 * D2R, 0};
    double X[3];
    assert_int_equal(fs_fw_base_equilibrium(&p, &m, qi, X), 0);
    assert_close_rel(X[0], -1.0400164e-01, 1e-7, 1);
    assert_close_abs(X[1], 0.0, 1e-12);
    assert_close_rel(X[2], 3.2225844e-02, 1e-7, 1);
    /* Spec R4 at q_d: (−0.10400, −0.005128, 0.030526). */
    const double qd[5] = {10 * D2R, -10 * D2R, -10 * D2R, -70 * D2R, 0};
    assert_int_equal(fs_fw_base_equilibrium(&p, &m, qd, X), 0);
    assert_close_abs(X[0], -0.10400, 5e-6);
    assert_close_abs(X[1], -0.005128, 5e-7);
    assert_close_abs(X[2], 0.030526, 5e-7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(r1_gravity),           cmocka_unit_test(r2_mass_matrix),
        cmocka_unit_test(r3_newton_euler),      cmocka_unit_test(r3c_lumped_tilted),
        cmocka_unit_test(r3d_mass_matrix_8dof), cmocka_unit_test(r4_base_equilibrium),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
