/* test_fw_exact.c — the step's exact savings give the very bits of the
 * code they replaced.
 *
 * The contact forces (wheels with the bogie warp, tool points) are checked
 * against a second implementation kept here: the straightforward code as it
 * stood before the savings (libm fmax, the stop's sine per evaluation, the
 * ground looked up through fs_fw_ground_at), on random poses and velocities
 * over level ground, a slope and a height field, with and without bogies,
 * at the bogie stops, lifted wheels and tools in the ground. The derived
 * constants fs_fw_params_finalize keeps (the bogie stop's warp, ...) are
 * checked by stepping a machine whose params say finalized = 0 (everything
 * recomputed per use by the code that computed them before: the chamber
 * areas, the valve edge coefficient, the bogie stop's warp) beside one that
 * uses them, over a long varied run: level ground, a slope, height fields,
 * bogie stops, tool contact, a tree picked up and put down, hydraulic faults,
 * every control mode and integrator, the whole state compared with memcmp
 * after every step; beside them a third run whose first stages evaluate
 * their ground forces instead of taking the last step's end's. The
 * level-ground path of the wheels is checked against the reference's
 * general lines on level ground, zero velocities included. */
#include "fs_test.h"

#include <stdio.h>
#include <string.h>

#include "core/linalg.h"
#include "forwarder/forwarder.h"
#include "forwarder/fw_contact.h"
#include "forwarder/fw_faults.h"
#include "forwarder/fw_terrain.h"

/* Deterministic pseudo-random numbers in [-1, 1] (no libc rand state). */
static double urand(uint64_t *x)
{
    *x = *x * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*x >> 11) / (double)(1ull << 52) - 1.0;
}

/* ------------------------------------------- reference contact forces */

static const double REF_SX[4] = {1, -1, -1, 1}, REF_SY[4] = {1, 1, -1, -1};
static const double REF_SW[4] = {1, -1, 1, -1};

static double ref_warp_balance(const double pen0[4], const double c[4], double w)
{
    double g = 0.0;
    for (int i = 0; i < 4; i++) {
        const double d = pen0[i] + REF_SW[i] * c[i] * w;
        if (d > 0.0)
            g += REF_SW[i] * c[i] * d;
    }
    return g;
}

static double ref_warp_root(const double pen0[4], const double c[4])
{
    double num = 0.0, den = 0.0;
    for (int i = 0; i < 4; i++)
        num += REF_SW[i] * c[i] * pen0[i], den += c[i] * c[i];
    const double w4 = -num / den;
    int all = 1;
    for (int i = 0; i < 4; i++)
        all &= pen0[i] + REF_SW[i] * c[i] * w4 > 0.0;
    if (all)
        return w4;
    double bp[4];
    for (int i = 0; i < 4; i++) {
        double v = -REF_SW[i] * pen0[i] / c[i];
        int j = i;
        for (; j > 0 && bp[j - 1] > v; j--)
            bp[j] = bp[j - 1];
        bp[j] = v;
    }
    double g[4];
    for (int k = 0; k < 4; k++)
        g[k] = ref_warp_balance(pen0, c, bp[k]);
    int k = 0;
    while (k < 4 && g[k] < 0.0)
        k++;
    if (k == 4 || k == 0) {
        const double sign = k == 0 ? -1.0 : 1.0;
        const int e = k == 0 ? 0 : 3;
        double slope = 0.0;
        for (int i = 0; i < 4; i++)
            if (REF_SW[i] == sign)
                slope += c[i] * c[i];
        if (!(g[e] == 0.0))
            return bp[e] - g[e] / slope;
    }
    if (g[k] == 0.0) {
        int m = k;
        while (m + 1 < 4 && g[m + 1] == 0.0)
            m++;
        return fmin(fmax(0.0, bp[k]), bp[m]);
    }
    return bp[k - 1] + (bp[k] - bp[k - 1]) * (-g[k - 1]) / (g[k] - g[k - 1]);
}

typedef struct ref_wheels {
    double P[4][3], pen[4], rate[4], warp;
    int at_stop;
} ref_wheels;

static void ref_wheels_at(const fs_fw_params *p, const fs_fw_frames *f, ref_wheels *ws)
{
    const double *R = f->R[0], hx = p->wheel_xy[0][0], hy = p->wheel_xy[0][1];
    const double d = p->wheel_depth;
    double a[3], b[3], e[3], wa[3], wb[3], we[3];
    for (int r = 0; r < 3; r++) {
        a[r] = hx * R[3 * r];
        b[r] = hy * R[3 * r + 1];
        e[r] = -d * R[3 * r + 2];
    }
    fs_v3_cross(wa, f->w[0], a);
    fs_v3_cross(wb, f->w[0], b);
    fs_v3_cross(we, f->w[0], e);
    const double ch[3] = {R[2], R[5], R[8]};
    double c[4], gx[4], gy[4], wc[3];
    for (int i = 0; i < 4; i++) {
        double V[3], h;
        for (int r = 0; r < 3; r++) {
            ws->P[i][r] = f->o[0][r] + REF_SX[i] * a[r] + REF_SY[i] * b[r] + e[r];
            V[r] = f->v[0][r] + REF_SX[i] * wa[r] + REF_SY[i] * wb[r] + we[r];
        }
        fs_fw_ground_at(p, ws->P[i][0], ws->P[i][1], &h, &gx[i], &gy[i]);
        ws->pen[i] = h - ws->P[i][2];
        ws->rate[i] = gx[i] * V[0] + gy[i] * V[1] - V[2];
        c[i] = fmax(ch[2] - gx[i] * ch[0] - gy[i] * ch[1], 1e-6);
    }
    ws->warp = 0.0;
    ws->at_stop = 0;
    if (!p->bogies)
        return;
    const double wmax = fabs(p->wheel_xy[0][0]) * sin(p->bogie_phi_max);
    double w = ref_warp_root(ws->pen, c);
    if (w > wmax || w < -wmax) {
        w = w > 0.0 ? wmax : -wmax;
        ws->at_stop = 1;
    }
    double num = 0.0, den = 0.0;
    fs_v3_cross(wc, f->w[0], ch);
    for (int i = 0; i < 4; i++) {
        const double s = REF_SW[i];
        for (int r = 0; r < 3; r++)
            ws->P[i][r] -= s * w * ch[r];
        ws->rate[i] -= s * w * (gx[i] * wc[0] + gy[i] * wc[1] - wc[2]);
        ws->pen[i] += s * c[i] * w;
        if (ws->pen[i] > 0.0)
            num += s * c[i] * ws->rate[i], den += c[i] * c[i];
    }
    const double wd = ws->at_stop || !(den > 0.0) ? 0.0 : -num / den;
    for (int i = 0; i < 4; i++)
        ws->rate[i] += REF_SW[i] * c[i] * wd;
    ws->warp = w;
}

/* The tool part: point Jacobian, velocity and force as fw_contact.c had them. */
static void ref_tool(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                     const double *qd, int frame, int body, int k, double *T, fs_fw_contact *out)
{
    const double *P = f->o[frame];
    double h, hx, hy, V[3], J[5][3], r0[3];
    fs_fw_ground_at(p, P[0], P[1], &h, &hx, &hy);
    const double inv = 1.0 / sqrt(1.0 + hx * hx + hy * hy);
    const double n[3] = {-hx * inv, -hy * inv, inv};
    const double pen = (h - P[2]) * inv;
    out->tool_pen[k] = pen;
    fs_v3_copy(out->tool_point[k], P);
    if (!(pen > 0.0))
        return;
    const int nj = body < m->n_arm ? body : m->n_arm;
    fs_v3_sub(r0, P, f->o[0]);
    for (int j = 1; j <= nj; j++) {
        const double *R = f->R[j], z[3] = {R[2], R[5], R[8]};
        double r[3];
        fs_v3_sub(r, P, f->o[j]);
        fs_v3_cross(J[j - 1], z, r);
    }
    double t[3];
    fs_v3_cross(t, f->w[0], r0);
    fs_v3_add(V, f->v[0], t);
    for (int j = 0; j < nj; j++)
        fs_v3_addscaled(V, J[j], qd[m->nb + j]);
    const double vn = fs_v3_dot(V, n);
    double Fn = p->tool_k * pen - p->tool_b * vn;
    if (!(Fn > 0.0))
        return;
    double vt[3], F[3];
    for (int a = 0; a < 3; a++)
        vt[a] = V[a] - vn * n[a];
    const double vts = sqrt(fs_v3_dot(vt, vt) + p->tool_v_slip * p->tool_v_slip);
    for (int a = 0; a < 3; a++)
        F[a] = Fn * n[a] - p->tool_mu * Fn * vt[a] / vts;
    for (int j = 0; j < nj; j++)
        T[m->nb + j] += fs_v3_dot(J[j], F);
    if (m->nb) {
        double mo[3];
        fs_v3_cross(mo, r0, F);
        T[0] += F[2];
        T[1] += fs_v3_dot(mo, f->base_axis_x);
        T[2] += mo[1];
    }
    fs_v3_add(out->tool_force, out->tool_force, F);
    fs_v3_copy(out->tool_f[k], F);
}

static void ref_contact_forces(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                               const double *qd, double *T, fs_fw_contact *out)
{
    memset(out, 0, sizeof *out);
    if (m->nb && p->contact == FS_FW_CONTACT_WHEELS) {
        ref_wheels ws;
        ref_wheels_at(p, f, &ws);
        for (int i = 0; i < 4; i++) {
            const double *P = ws.P[i];
            double F = 0.0;
            if (ws.pen[i] > 0.0) {
                F = p->wheel_k * ws.pen[i] + p->wheel_b * ws.rate[i];
                F = F > 0.0 ? F : 0.0;
            }
            if (F > 0.0) {
                const double rx = P[0] - f->o[0][0], ry = P[1] - f->o[0][1];
                T[0] += F;
                T[1] += F * (ry * f->base_axis_x[0] - rx * f->base_axis_x[1]);
                T[2] += -F * rx;
            }
            out->wheel_load[i] = F;
            out->wheel_pen[i] = ws.pen[i];
            fs_v3_copy(out->wheel_point[i], P);
        }
        out->bogie_warp = ws.warp;
        out->bogie_stop = ws.at_stop;
    }
    if (!p->tool_contact)
        return;
    const int na = m->n_arm;
    if (na == 5) {
        ref_tool(p, m, f, qd, 5, 5, 0, T, out);
        ref_tool(p, m, f, qd, na + 1, na, 1, T, out);
    } else {
        ref_tool(p, m, f, qd, na + 1, na, 0, T, out);
    }
}

/* ------------------------------------------------------------ scenes */

enum { TERRAIN_LEVEL, TERRAIN_SLOPE, TERRAIN_BUMPS, TERRAIN_TWIST, N_TERRAINS };

/* A 40 × 40 height field of 1 m cells around the machine: bumps of
 * ±0.25 m over 6 m on a rise, and a twist h = k (x − x0)(y − y0) that warps
 * the bogies by about k · 1.2 m² (k = 0.35: past their stop of 0.30 m). */
static void bumpy_grid(fs_fw_params *p, double twist)
{
    static char csv[40 * 40 * 16];
    size_t len = 0;
    for (int j = 0; j < 40; j++) {
        for (int i = 0; i < 40; i++)
            len += (size_t)snprintf(csv + len, sizeof csv - len, "%s%.6f", i ? "," : "",
                                    0.25 * sin(1.1 * i) * cos(0.9 * j) + 0.05 * i +
                                        twist * (i - 19.5) * (j - 20.2));
        csv[len++] = '\n';
    }
    csv[len] = '\0';
    char err[200];
    assert_int_equal(fs_fw_params_set(p, "terrain_grid", 0, csv, err, sizeof err), 0);
    assert_int_equal(fs_fw_params_set(p, "terrain_cell", 1.0, NULL, err, sizeof err), 0);
    p->terrain.place_x = 19.5, p->terrain.place_y = 20.2, p->terrain.place_yaw = 0.3;
}

static void make(fs_fw_params *p, fs_fw_variant v, fs_fw_control c, int terrain, int bogies,
                 fs_fw_integrator integrator)
{
    char err[200];
    fs_fw_params_default(p);
    p->variant = v, p->control = c, p->bogies = bogies, p->integrator = integrator;
    if (terrain == TERRAIN_SLOPE) {
        p->terrain.kind = FS_FW_GROUND_PLANE, p->terrain.slope = 0.2, p->terrain.heading = 0.7;
    } else if (terrain == TERRAIN_BUMPS) {
        bumpy_grid(p, 0.02);
    } else if (terrain == TERRAIN_TWIST) {
        bumpy_grid(p, 0.35);
    }
    if (fs_fw_params_finalize(p, err, sizeof err) != 0)
        fail_msg("finalize: %s", err);
}

/* The contact code on random states, against the reference: wide base
 * tilts and heights (lift-off, stops), arm poses that put the tools in the
 * ground, some velocities exactly zero (the signs of zero). */
static void contact_forces_match_reference(void **st)
{
    (void)st;
    static const fs_fw_variant vs[2] = {FS_FW_8DOF, FS_FW_6DOF};
    uint64_t seed = 5;
    int stops = 0, lifted = 0, tools = 0, warped = 0;
    for (int v = 0; v < 2; v++)
        for (int terrain = 0; terrain < N_TERRAINS; terrain++)
            for (int bogies = 0; bogies < 2; bogies++) {
                static fs_fw_params p;
                make(&p, vs[v], FS_FW_CTRL_HYDRAULIC, terrain, bogies, FS_FW_INTEGRATOR_FULL);
                const fs_fw_mech *m = &p.mech;
                for (int trial = 0; trial < 400; trial++) {
                    double q[FS_FW_NMAX], qd[FS_FW_NMAX];
                    const int still = trial % 7 == 0;
                    q[0] = -0.05 + 0.15 * urand(&seed);
                    q[1] = 0.15 * urand(&seed), q[2] = 0.15 * urand(&seed);
                    for (int i = 3; i < p.n; i++)
                        q[i] = 1.6 * urand(&seed);
                    for (int i = 0; i < p.n; i++)
                        qd[i] = still ? 0.0 : 0.7 * urand(&seed);
                    fs_fw_frames f;
                    fs_fw_frames_libm(m, q, qd, FS_FW_FRAMES_VELOCITIES, &f);
                    double T1[FS_FW_NMAX] = {0}, T2[FS_FW_NMAX] = {0};
                    fs_fw_contact c1, c2;
                    fs_fw_contact_forces(&p, m, &f, qd, 1, T1, &c1);
                    ref_contact_forces(&p, m, &f, qd, T2, &c2);
                    assert_memory_equal(T1, T2, sizeof T1);
                    assert_memory_equal(&c1, &c2, sizeof c1);
                    /* and without the out struct (the stages' call) */
                    double T3[FS_FW_NMAX] = {0};
                    fs_fw_contact_forces(&p, m, &f, qd, 1, T3, NULL);
                    assert_memory_equal(T1, T3, sizeof T1);
                    assert_true(fs_fw_contact_energy(&p, m, &f) >= 0.0);
                    stops += c1.bogie_stop;
                    warped += c1.bogie_warp != 0.0;
                    tools += c1.tool_force[2] != 0.0;
                    for (int i = 0; i < FS_FW_NWHEELS; i++)
                        lifted += c1.wheel_load[i] == 0.0 && c1.wheel_pen[i] < 0.0;
                }
            }
    print_message("stops %d warped %d tools %d lifted %d\n", stops, warped, tools, lifted);
    /* the states covered what the savings touch */
    assert_true(stops > 50 && warped > 200 && tools > 50 && lifted > 200);
}

/* --------------------------------------------------- whole-step runs */

static const fs_model *M = &fs_forwarder_model;

static void inject(const fs_fw_params *p, fs_fw_state *s, uint32_t kind, uint32_t target,
                   double value, int clear)
{
    fs_fault f = {.kind = kind, .target = target, .clear = (uint32_t)clear, .value = value};
    const char *why = NULL;
    assert_int_equal(fs_fault_check(M, &f, &why), 0);
    M->fault(p, s, &f);
}

/* Step a and b side by side (b's params unfinalized: every derived value
 * recomputed where it is used) under varied commands for `steps` steps,
 * with faults injected and cleared on the way, comparing the states. A
 * third state, e, steps with a's params but without the ground forces the
 * last step's end left for the first stage (ground_valid cleared before
 * every step, so every stage evaluates its own): the held integrators'
 * reuse of them must give the same bits. */
static void run_pair(const fs_fw_params *p, int steps, int *tool_steps, int *stop_steps)
{
    static fs_fw_params r;
    r = *p;
    r.finalized = 0;
    static fs_fw_state a, b, e;
    fs_fw_state_init(p, &a);
    b = a;
    e = a;
    fs_fw_command c;
    fs_fw_command_neutral(p, &c);
    for (int n = 0; n < steps; n++) {
        const double t = n * 1e-3;
        /* swing, boom down hard (the head into the ground), stick */
        c.axis[0] = 0.8 * sin(1.3 * t);
        c.axis[1] = n < steps / 2 ? -1.0 : 0.9 * sin(2.1 * t);
        c.axis[2] = 0.9 * cos(1.7 * t);
        for (int i = 0; i < 3; i++)
            c.setpoint[i] = 0.5 * c.axis[i] + (i == 1 ? -0.4 : 0.0);
        c.tree_mass = n >= steps / 3 && n < 2 * steps / 3 ? 600.0 : p->tree_mass;
        if (n == steps / 4) {
            inject(p, &a, FS_FW_FAULT_LINE, 1, 0.3, 0);
            inject(&r, &b, FS_FW_FAULT_LINE, 1, 0.3, 0);
            inject(p, &e, FS_FW_FAULT_LINE, 1, 0.3, 0);
        }
        if (n == steps / 3) {
            inject(p, &a, FS_FW_FAULT_STUCK, 2, 0.0, 0);
            inject(&r, &b, FS_FW_FAULT_STUCK, 2, 0.0, 0);
            inject(p, &e, FS_FW_FAULT_STUCK, 2, 0.0, 0);
        }
        if (n == steps / 2) {
            inject(p, &a, FS_FW_FAULT_SUPPLY, 0, 0.5, 0);
            inject(&r, &b, FS_FW_FAULT_SUPPLY, 0, 0.5, 0);
            inject(p, &e, FS_FW_FAULT_SUPPLY, 0, 0.5, 0);
        }
        if (n == 3 * steps / 4)
            for (uint32_t k = 0; k < FS_FW_N_FAULTS; k++) {
                const uint32_t target = k == FS_FW_FAULT_SUPPLY ? 0 : 1 + (k == FS_FW_FAULT_STUCK);
                inject(p, &a, k, target, 0, 1);
                inject(&r, &b, k, target, 0, 1);
                inject(p, &e, k, target, 0, 1);
            }
        fs_fw_step(p, &a, &c, 1e-3);
        fs_fw_step(&r, &b, &c, 1e-3);
        e.ground_valid = 0;
        fs_fw_step(p, &e, &c, 1e-3);
        assert_memory_equal(&a, &b, sizeof a);
        /* A frozen or undone step leaves e's cleared flag as it was. */
        if (a.fault || a.overturned)
            e.ground_valid = a.ground_valid;
        assert_memory_equal(&a, &e, sizeof a);
        *tool_steps += a.tool_force[2] != 0.0;
        *stop_steps += a.bogie_stop;
    }
    assert_false(a.fault);
}

static void step_bit_identical_varied_run(void **st)
{
    (void)st;
    static const fs_fw_control ctl[3] = {FS_FW_CTRL_HYDRAULIC, FS_FW_CTRL_JOYSTICK,
                                         FS_FW_CTRL_SETPOINT};
    int tool_steps = 0, stop_steps = 0;
    for (int terrain = 0; terrain < N_TERRAINS; terrain++)
        for (int k = 0; k < 3; k++) {
            static fs_fw_params p;
            /* every integrator, one per terrain and mode in turn */
            make(&p, FS_FW_8DOF, ctl[k], terrain, 1, (fs_fw_integrator)((terrain + k) % 3));
            run_pair(&p, 3000, &tool_steps, &stop_steps);
        }
    print_message("tool contact in %d steps, bogies at the stop in %d\n", tool_steps, stop_steps);
    assert_true(tool_steps > 1000 && stop_steps > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(contact_forces_match_reference),
        cmocka_unit_test(step_bit_identical_varied_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
