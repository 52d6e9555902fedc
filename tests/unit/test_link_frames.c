/* test_link_frames.c — each machine's link frames (model.h link_frames),
 * which the gateway publishes as foxglove.FrameTransforms.
 *
 * The frames are composed here (parent before child, R = R_p R, p = p_p +
 * R_p p) and the world poses compared with independent expectations: the
 * forwarder's stick tip by the thesis's closed form (Eq. 2.53–2.57) written
 * out below, its last link's x axis by the elevation q2+q3+q4 (x4 = (c1 ce,
 * s1 ce, se)), the grapple by the closed-form fs_fw_grapple_position, the
 * base by its bounce and roll/pitch; the shovel's dipper by the planar
 * closed form fs_sh_fk and fs_sh_rot05, its boom foot, saddle and handle
 * axis by the observation's own closed-form points. Every rotation must be
 * orthonormal. */
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "forwarder/forwarder.h"
#include "forwarder/fw_kinematics.h"
#include "fs_test.h"
#include "shovel/shovel.h"
#include "shovel/shovel_kin.h"

typedef struct world {
    unsigned n;
    const char *name[FS_MAX_LINK_FRAMES];
    double r[FS_MAX_LINK_FRAMES][9], p[FS_MAX_LINK_FRAMES][3];
} world;

static void compose(const fs_link_frame *f, unsigned n, world *w)
{
    assert_true(n >= 1 && n <= FS_MAX_LINK_FRAMES);
    w->n = n;
    for (unsigned i = 0; i < n; i++) {
        w->name[i] = f[i].name;
        static const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, zero[3] = {0, 0, 0};
        const double *rp = eye, *pp = zero;
        if (f[i].parent >= 0) {
            assert_true((unsigned)f[i].parent < i); /* parents first */
            rp = w->r[f[i].parent], pp = w->p[f[i].parent];
        }
        for (int a = 0; a < 3; a++) {
            w->p[i][a] = pp[a];
            for (int b = 0; b < 3; b++) {
                w->p[i][a] += rp[3 * a + b] * f[i].p[b];
                double s = 0;
                for (int k = 0; k < 3; k++)
                    s += rp[3 * a + k] * f[i].r[3 * k + b];
                w->r[i][3 * a + b] = s;
            }
        }
        /* RᵀR = I */
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double s = 0;
                for (int k = 0; k < 3; k++)
                    s += f[i].r[3 * k + a] * f[i].r[3 * k + b];
                assert_close_abs(s, a == b ? 1.0 : 0.0, 1e-12);
            }
    }
}

static int frame(const world *w, const char *name)
{
    for (unsigned i = 0; i < w->n; i++)
        if (!strcmp(w->name[i], name))
            return (int)i;
    fail_msg("no frame %s", name);
    return -1;
}

static void assert_point(const double got[3], const double want[3], double tol)
{
    for (int k = 0; k < 3; k++)
        assert_close_abs(got[k], want[k], tol);
}

/* A forwarder of `params` at arm angles q (and base z, roll, pitch). */
static void fw_at(const char *params, const double q[5], const double base[3], fs_fw_params **pp,
                  fs_fw_obs *o, world *w)
{
    char err[256];
    fs_fw_params *p = fs_catalog_params_text(&fs_forwarder_model, params, err, sizeof err);
    if (!p)
        fail_msg("params: %s", err);
    fs_fw_state *s = calloc(1, sizeof *s);
    fs_forwarder_model.state_init(p, s);
    for (int i = 0; i < p->nb; i++)
        s->q[i] = base[i];
    for (int i = 0; i < p->n_arm; i++)
        s->q[p->nb + i] = q[i];
    fs_forwarder_model.observe(p, s, o);
    fs_link_frame f[FS_MAX_LINK_FRAMES];
    assert_non_null(fs_forwarder_model.link_frames);
    unsigned n = fs_forwarder_model.link_frames(p, o, f);
    assert_int_equal(n, p->n_arm + 2u);
    compose(f, n, w);
    free(s);
    *pp = p;
}

/* Thesis Eq. 2.53–2.57: the stick tip in frame 0. */
static void thesis_tip(const fs_fw_params *p, const double q[3], double x[3])
{
    double r = p->l1 + p->l2 * cos(q[1]) + p->l3 * cos(q[1] + q[2]);
    x[0] = cos(q[0]) * r;
    x[1] = sin(q[0]) * r;
    x[2] = p->d1 + p->l2 * sin(q[1]) + p->l3 * sin(q[1] + q[2]);
}

static void test_forwarder_5dof_fixed_base(void **st)
{
    (void)st;
    const double q[5] = {0.4, 0.35, -1.2, -0.3, 0.2};
    fs_fw_params *p;
    fs_fw_obs o;
    world w;
    fw_at("{\"variant\": \"5dof\", \"limits\": 0}", q, NULL, &p, &o, &w);
    double tip[3], grapple[3];
    thesis_tip(p, q, tip);
    /* frame 4 (the pin's) sits at the stick tip */
    assert_point(w.p[frame(&w, "pin")], tip, 1e-12);
    fs_fw_grapple_position(p, q, grapple);
    assert_point(w.p[frame(&w, "grapple")], grapple, 1e-12);
    assert_point(w.p[frame(&w, "grapple")], o.grapple, 1e-12);
    /* the pin's x axis points along the elevation q2 + q3 + q4 */
    double e = q[1] + q[2] + q[3];
    const double x4[3] = {cos(q[0]) * cos(e), sin(q[0]) * cos(e), sin(e)};
    const double *r4 = w.r[frame(&w, "pin")];
    const double got[3] = {r4[0], r4[3], r4[6]};
    assert_point(got, x4, 1e-12);
    /* the base is the world on a fixed, untilted base */
    const double zero[3] = {0, 0, 0};
    assert_point(w.p[frame(&w, "base")], zero, 0);
    free(p);
}

static void test_forwarder_3dof_ends_at_the_tip(void **st)
{
    (void)st;
    const double q[5] = {-0.7, 0.5, -0.9, 0, 0};
    fs_fw_params *p;
    fs_fw_obs o;
    world w;
    fw_at("{\"variant\": \"3dof\", \"limits\": 0}", q, NULL, &p, &o, &w);
    double tip[3];
    thesis_tip(p, q, tip);
    assert_point(w.p[frame(&w, "tip")], tip, 1e-12);
    assert_point(w.p[frame(&w, "tip")], o.tip, 1e-12);
    free(p);
}

static void test_forwarder_8dof_moving_base(void **st)
{
    (void)st;
    const double q[5] = {0.2, 0.3, -1.0, -0.4, 0.1};
    const double base[3] = {0.05, 0.04, -0.03}; /* z, roll, pitch */
    fs_fw_params *p;
    fs_fw_obs o;
    world w;
    fw_at("{\"variant\": \"8dof\", \"base_mode\": \"exact\", \"limits\": 0}", q, base, &p, &o, &w);
    /* base: bounce along world z, orientation Ry(pitch) Rx(roll) */
    int b = frame(&w, "base");
    const double pb[3] = {0, 0, base[0]};
    assert_point(w.p[b], pb, 1e-15);
    double cr = cos(base[1]), sr = sin(base[1]), cp = cos(base[2]), sp = sin(base[2]);
    const double rb[9] = {cp, sp * sr, sp * cr, 0, cr, -sr, -sp, cp * sr, cp * cr};
    for (int k = 0; k < 9; k++)
        assert_close_abs(w.r[b][k], rb[k], 1e-15);
    assert_point(w.p[frame(&w, "grapple")], o.grapple, 1e-12);
    assert_point(w.p[frame(&w, "pin")], o.tip, 1e-12);
    free(p);
}

static void test_shovel_chain_matches_closed_form(void **st)
{
    (void)st;
    char err[256];
    fs_shovel_params *p = fs_catalog_params_text(&fs_shovel_model, "{}", err, sizeof err);
    assert_non_null(p);
    fs_shovel_state *s = calloc(1, sizeof *s);
    fs_shovel_model.state_init(p, s);
    const double q[3] = {0.6, -0.4, 5.5};
    memcpy(s->q, q, sizeof q);
    fs_shovel_obs o;
    fs_shovel_model.observe(p, s, &o);
    fs_link_frame f[FS_MAX_LINK_FRAMES];
    unsigned n = fs_shovel_model.link_frames(p, &o, f);
    assert_int_equal(n, 6);
    world w;
    compose(f, n, &w);
    double p0[3], r05[9];
    fs_sh_fk(p, q, p0);
    fs_sh_rot05(q, r05);
    int d = frame(&w, "dipper");
    assert_point(w.p[d], p0, 1e-9);
    for (int k = 0; k < 9; k++)
        assert_close_abs(w.r[d][k], r05[k], 1e-12);
    assert_point(w.p[frame(&w, "boom")], o.boom_foot0, 1e-9);
    assert_point(w.p[frame(&w, "saddle")], o.saddle0, 1e-9);
    assert_point(w.p[frame(&w, "handle_axis")], o.handle_axis0, 1e-9);
    free(s);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_forwarder_5dof_fixed_base),
        cmocka_unit_test(test_forwarder_3dof_ends_at_the_tip),
        cmocka_unit_test(test_forwarder_8dof_moving_base),
        cmocka_unit_test(test_shovel_chain_matches_closed_form),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
