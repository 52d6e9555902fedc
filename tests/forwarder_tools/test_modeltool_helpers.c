/* The generic helpers of fieldsim-model (json_util, sim_util, urdf): strict
 * JSON → parameters and commands through the models' own tables, CSV
 * through the observation table, and the URDF writer on a chain with every
 * joint type (revolute, fixed, prismatic, as the shovel has), checked by
 * loading it in MuJoCo and comparing M and the bias forces with core/chain. */
#include "fs_test.h"
#include "core/chain.h"
#include "core/linalg.h"
#include "forwarder/forwarder.h"
#include "json_util.h"
#include "mujoco_bench.h"
#include "sim_util.h"
#include "urdf.h"

#include <stdlib.h>
#include <string.h>

static int set_fw(void *p, const char *key, double number, const char *text, char *err,
                  size_t errlen)
{
    return fs_fw_params_set(p, key, number, text, err, errlen);
}

static void test_apply_params(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    char err[200];
    json_t *j = json_loads("{\"variant\": \"5dof\", \"m\": [1, 2, 3, 4, 5], \"p_supply\": 2e7, "
                           "\"check_valves\": false}",
                           0, NULL);
    assert_non_null(j);
    assert_int_equal(fs_catalog_apply(set_fw, &p, j, err, sizeof err), 0);
    json_decref(j);
    assert_int_equal(p.variant, FS_FW_5DOF);
    for (int i = 0; i < 5; i++)
        assert_close_abs(p.m[i], i + 1.0, 0);
    assert_close_abs(p.p_supply, 2e7, 0);
    assert_int_equal(p.check_valves, 0);

    const char *bad[] = {"{\"m\": [1, \"x\"]}", "{\"variant\": \"9dof\"}", "[1, 2]",
                         "{\"nonesuch\": 1}", "{\"g\": null}"};
    const char *why[] = {"m[1]", "variant", "object", "nonesuch", "g"};
    for (int k = 0; k < 5; k++) {
        j = json_loads(bad[k], 0, NULL);
        assert_non_null(j);
        err[0] = 0;
        assert_int_equal(fs_catalog_apply(set_fw, &p, j, err, sizeof err), -1);
        if (!strstr(err, why[k]))
            fail_msg("'%s' -> '%s' does not name '%s'", bad[k], err, why[k]);
        json_decref(j);
    }
}

static void test_assignment(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    char err[200];
    assert_int_equal(fs_json_apply_assignment("g=9.7", set_fw, &p, err, sizeof err), 0);
    assert_close_abs(p.g, 9.7, 0);
    assert_int_equal(fs_json_apply_assignment("variant=3dof", set_fw, &p, err, sizeof err), 0);
    assert_int_equal(p.variant, FS_FW_3DOF);
    assert_int_equal(fs_json_apply_assignment("q0[1]=0.25", set_fw, &p, err, sizeof err), 0);
    assert_close_abs(p.q0[1], 0.25, 0);
    const char *bad[] = {"g=", "=3", "g", "g=inf", "g=1e999", "g=nan"};
    for (int k = 0; k < 6; k++)
        assert_int_equal(fs_json_apply_assignment(bad[k], set_fw, &p, err, sizeof err), -1);
}

static void test_command_from_json(void **st)
{
    (void)st;
    const fs_model *M = &fs_forwarder_model;
    fs_fw_command c;
    memset(&c, 0, sizeof c);
    char err[200];
    static const char *const ignore[] = {"t", NULL};
    json_t *j = json_loads("{\"t\": 3, \"axis\": [0.1, 0.2, 0.3], \"tree_mass\": 5, \"reset\": 2}",
                           0, NULL);
    assert_int_equal(fs_sim_command_from_json(M, &c, j, ignore, err, sizeof err), 0);
    json_decref(j);
    assert_close_abs(c.axis[2], 0.3, 0);
    assert_close_abs(c.tree_mass, 5, 0);
    assert_int_equal(c.reset, 2);
    const char *bad[] = {"{\"warp\": 1}",    "{\"axis\": [1, 2]}",         "{\"reset\": -1}",
                         "{\"reset\": 1.5}", "{\"tree_mass\": \"heavy\"}", "{\"t\": 1}"};
    for (int k = 0; k < 6; k++) {
        j = json_loads(bad[k], 0, NULL);
        assert_int_equal(fs_sim_command_from_json(M, &c, j, NULL, err, sizeof err), -1);
        json_decref(j);
    }
}

/* The CSV has one column per observation value, and reading a row back gives
 * the observation's numbers. */
static void test_csv_round_trip(void **st)
{
    (void)st;
    const fs_model *M = &fs_forwarder_model;
    fs_fw_params p;
    fs_fw_params_default(&p);
    char err[200];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_fw_state s;
    fs_fw_obs o;
    fs_fw_state_init(&p, &s);
    fs_fw_observe(&p, &s, &o);
    unsigned char mask[64];
    assert_int_equal(fs_sim_select_fields(M, "tip,tip_speed,variant", mask, err, sizeof err), 0);
    assert_int_equal(fs_sim_select_fields(M, "tip,bogus", mask, err, sizeof err), -1);
    assert_int_equal(fs_sim_select_fields(M, NULL, mask, err, sizeof err), 0);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    fs_sim_csv_header(M, mask, f);
    fs_sim_csv_row(M, mask, 1.5, &o, f);
    fclose(f);
    unsigned want_cols = 1;
    for (unsigned i = 0; i < M->n_obs_fields; i++)
        want_cols += M->obs_fields[i].count;
    char *row = strchr(buf, '\n') + 1;
    unsigned hc = 1, rc = 1;
    for (char *q = buf; q < row; q++)
        hc += *q == ',';
    for (char *q = row; *q; q++)
        rc += *q == ',';
    assert_int_equal(hc, want_cols);
    assert_int_equal(rc, want_cols);
    /* find "tip_speed" in the header and read that column of the row */
    int col = 0;
    char *h = buf;
    for (char *tok = h; tok < row; col++) {
        size_t n = strcspn(tok, ",\n");
        if (n == 9 && !strncmp(tok, "tip_speed", 9))
            break;
        tok += n + 1;
    }
    char *v = row;
    for (int k = 0; k < col; k++)
        v = strchr(v, ',') + 1;
    assert_close_rel(strtod(v, NULL), o.tip_speed, 1e-9, 1e-12);
    free(buf);
}

/* A shovel-like chain: revolute, fixed, revolute, fixed, prismatic, with
 * general inertias, exported and loaded by MuJoCo. */
static void test_urdf_all_joint_types(void **st)
{
    (void)st;
    fs_chain c = {.n_links = 5};
    const fs_joint_type types[5] = {FS_JOINT_REVOLUTE, FS_JOINT_FIXED, FS_JOINT_REVOLUTE,
                                    FS_JOINT_FIXED, FS_JOINT_PRISMATIC};
    for (int i = 0; i < 5; i++) {
        fs_link *l = &c.link[i];
        l->type = types[i];
        l->alpha = (i % 2 ? -0.7 : 0.4) * (i + 1);
        l->a = 0.3 * i;
        l->d = 0.2 - 0.1 * i;
        l->theta = 0.1 * i;
        l->mass = 10.0 + i;
        l->com[0] = 0.1 * i, l->com[1] = -0.05, l->com[2] = 0.02 * i;
        double ic[9];
        fs_inertia_tensor(ic, 2.0 + i, 3.0, 2.5 + 0.5 * i, 0.1, -0.2, 0.05);
        memcpy(l->inertia, ic, sizeof ic);
    }
    assert_int_equal(fs_chain_finalize(&c), 3);
    fs_urdf_opts o = {.robot = "test_chain", .base_rpy = {0.2, -0.1, 0.3}};
    char *urdf = fs_urdf_string(&c, &o);
    assert_non_null(urdf);
    char err[1200];
    fs_mj *mj = fs_mj_load_urdf(urdf, err, sizeof err);
    if (!mj)
        fail_msg("%s", err);
    free(urdf);
    assert_int_equal(fs_mj_nv(mj), 3);
    const double q[3] = {0.3, -0.8, 0.25}, qd[3] = {0.4, -0.3, 0.2};
    double Mm[9], Mj[9], hm[3], hj[3], zero[3] = {0, 0, 0};
    fs_chain_mass_matrix(&c, q, Mm);
    /* gravity in frame 0 for a base rotated by rpy: R^T (0, 0, g) */
    double rx[9], ry[9], rz[9], t[9], r[9];
    fs_rot_x(rx, 0.2), fs_rot_y(ry, -0.1), fs_rot_z(rz, 0.3);
    fs_m3_mul(t, ry, rx);
    fs_m3_mul(r, rz, t);
    const double up[3] = {0, 0, 9.81};
    fs_base_motion bm = {{0}};
    fs_m3_tmulv(bm.vd, r, up);
    fs_chain_rne(&c, q, qd, zero, &bm, NULL, hm, NULL);
    fs_mj_dynamics(mj, q, qd, Mj, hj);
    /* MuJoCo fuses the fixed links and re-diagonalises their inertia: ~1e-9 */
    double sm = 0;
    for (int i = 0; i < 9; i++)
        sm = fmax(sm, fabs(Mm[i]));
    for (int i = 0; i < 9; i++)
        assert_close_abs(Mj[i], Mm[i], 1e-8 * sm);
    for (int i = 0; i < 3; i++)
        assert_close_rel(hj[i], hm[i], 1e-7, 1.0);
    fs_mj_free(mj);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_apply_params),         cmocka_unit_test(test_assignment),
        cmocka_unit_test(test_command_from_json),    cmocka_unit_test(test_csv_round_trip),
        cmocka_unit_test(test_urdf_all_joint_types),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
