/* test_fw_ground.c — the forwarder on real ground: terrain, per-wheel
 * contacts, the force–angle tip-over measure, tool contact.
 *
 * Expectations are computed here by hand from the thesis's numbers (tire
 * stiffness from Table 4.2, spacings 3.124 / 3.048 m of Sec 4.3), from
 * statics of a rigid body on four vertical supports, from the centre of mass
 * of the bodies (masses and COMs from the parameters, poses from the
 * reference kinematics fs_fw_body_poses), and from conservation of energy. */
#include "fs_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/linalg.h"
#include "forwarder/forwarder.h"
#include "forwarder/fw_stability.h"

#define D2R (M_PI / 180.0)

static const double L_ROLL = 3.124, L_PITCH = 3.048; /* Sec 4.3 */
static const double K_TIRE = 49.23e3 * 9.81;         /* Table 4.2 end-point slope [N/m] */

static void finalize(fs_fw_params *p)
{
    char err[200];
    if (fs_fw_params_finalize(p, err, sizeof err) != 0)
        fail_msg("finalize: %s", err);
}

static double total_mass(const fs_fw_params *p, double load)
{
    double m = p->m0 + load;
    for (int i = 0; i < p->n_arm; i++)
        m += p->m[i];
    return m;
}

/* Centre of mass from the parameters' masses and COMs, the poses of the
 * reference kinematics and, optionally, a point mass at the end point. */
static void com_of(const fs_fw_params *p, const double *q, double load, double c[3])
{
    fs_fw_mech m;
    fs_fw_mech_build(p, 0.0, &m); /* no load merged: the load is added below */
    double r[FS_CHAIN_MAX_LINKS + 2][9], pos[FS_CHAIN_MAX_LINKS + 2][3];
    fs_fw_body_poses(&m, q, r, pos);
    double M = p->m0, s[3];
    /* Base COM: frame 0 on a compliant base. */
    fs_v3_scale(s, pos[0], p->m0);
    for (int i = 0; i < p->n_arm; i++) {
        double d[3];
        fs_m3_mulv(d, r[i + 1], p->com[i]);
        for (int k = 0; k < 3; k++)
            s[k] += p->m[i] * (pos[i + 1][k] + d[k]);
        M += p->m[i];
    }
    for (int k = 0; k < 3; k++)
        s[k] += load * pos[p->n_arm + 1][k];
    M += load;
    fs_v3_scale(c, s, 1.0 / M);
}

/* Wheel ground points at base pose (z, roll, pitch): body points
 * (±l_pitch/2, ±l_roll/2, −depth), order FL, RL, RR, FR. */
static void wheel_points(const double *q, double depth, double P[4][3])
{
    const double cx = cos(q[1]), sx = sin(q[1]), cy = cos(q[2]), sy = sin(q[2]);
    const double R[9] = {cy, sy * sx, sy * cx, 0, cx, -sx, -sy, cy * sx, cy * cx};
    const double sgx[4] = {1, -1, -1, 1}, sgy[4] = {1, 1, -1, -1};
    for (int i = 0; i < 4; i++) {
        const double b[3] = {sgx[i] * L_PITCH / 2, sgy[i] * L_ROLL / 2, -depth};
        fs_m3_mulv(P[i], R, b);
        P[i][2] += q[0];
    }
}

/* Level ground at rest: the wheel loads are the static solution of a rigid
 * body on four vertical springs — Σ F = W, Σ F (x − c_x) = 0,
 * Σ F (y − c_y) = 0, and planar deflection (F_FL + F_RR = F_RL + F_FR) — and
 * sum to the machine's weight. */
static void level_ground_static_loads(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.control = FS_FW_CTRL_SETPOINT;
    finalize(&p);
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    fs_fw_obs o;
    fs_fw_observe(&p, &s, &o);
    const double W = total_mass(&p, 0.0) * p.g;
    assert_close_abs(o.tool_force[2], 0.0, 0.0); /* the ready pose is clear of the ground */
    assert_close_rel(o.wheel_load[0] + o.wheel_load[1] + o.wheel_load[2] + o.wheel_load[3], W, 1e-9,
                     1);
    double c[3], P[4][3];
    com_of(&p, s.q, 0.0, c);
    wheel_points(s.q, 1.2, P);
    double A[16], b[4] = {W, W * c[0], W * c[1], 0.0}, F[4];
    for (int i = 0; i < 4; i++) {
        A[i] = 1.0;
        A[4 + i] = P[i][0];
        A[8 + i] = P[i][1];
        A[12 + i] = (i == 0 || i == 2) ? 1.0 : -1.0;
    }
    assert_int_equal(fs_lu_solve(4, A, b, F), 0);
    for (int i = 0; i < 4; i++)
        assert_close_rel(o.wheel_load[i], F[i], 1e-7, 1);
    assert_int_equal(o.wheel_contact, 0xf);
    /* The arm reaches forward: the front wheels carry more. */
    assert_true(o.wheel_load[0] > o.wheel_load[1]);
}

/* The per-wheel contact linearised on level ground gives back the thesis's
 * lumped K and B (Tables 4.3/4.4): K_z = 4k, K_roll = k l_roll²,
 * K_pitch = k l_pitch², B likewise with b = b_z/4 — plus the term the lumped
 * model leaves out, the supported load W_s acting at the wheel depth h
 * below the centre of mass: −W_s h on roll and pitch. Derived at
 * qx = qy = 0, z < 0, where W_s = 4k|z|. */
static void wheels_linearise_to_lumped(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.tool_contact = 0;
    finalize(&p);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    const double z = -0.1, h = 1.2, eps = 1e-6;
    double q[8] = {z, 0, 0, 0, 1.0, -1.9, -0.7, 0}, qd[8] = {0};
    double K[9], B[9], T0[8], T1[8];
    fs_fw_ground_generalized(&p, &m, q, qd, T0, NULL);
    for (int j = 0; j < 3; j++) {
        double qq[8], vv[8];
        memcpy(qq, q, sizeof q);
        qq[j] += eps;
        fs_fw_ground_generalized(&p, &m, qq, qd, T1, NULL);
        for (int i = 0; i < 3; i++)
            K[3 * i + j] = -(T1[i] - T0[i]) / eps;
        memcpy(vv, qd, sizeof qd);
        vv[j] = 1e-3;
        fs_fw_ground_generalized(&p, &m, q, vv, T1, NULL);
        for (int i = 0; i < 3; i++)
            B[3 * i + j] = -(T1[i] - T0[i]) / 1e-3;
    }
    const double k = K_TIRE, Ws = 4 * k * -z;
    assert_close_rel(T0[0], Ws, 1e-6, 1); /* Table 4.3 rounds k_z to 7 digits */
    assert_close_rel(K[0], 4 * k, 1e-5, 1);
    assert_close_rel(K[4], k * L_ROLL * L_ROLL - Ws * h, 1e-5, 1);
    assert_close_rel(K[8], k * L_PITCH * L_PITCH - Ws * h, 1e-5, 1);
    /* and so the lumped model's own numbers, Table 4.3 */
    assert_close_rel(K[4] + Ws * h, p.k_roll, 1e-5, 1);
    assert_close_rel(K[8] + Ws * h, p.k_pitch, 1e-5, 1);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (i != j)
                assert_close_abs(K[3 * i + j], 0.0, 1e-6 * p.k_roll);
    /* B: the single-tire damping 1340 N s/m (Eq. 4.15) at the same spacings;
     * Table 4.4 rounds b_roll, b_pitch to 4 digits. */
    const double b = 2 * 0.035 * sqrt(k * 759.0);
    assert_close_rel(B[0], 4 * b, 1e-3, 1);
    assert_close_rel(B[4], 13080, 1e-3, 1);
    assert_close_rel(B[8], 12450, 1e-3, 1);
}

/* A wheel lifts off: dropped from above its undeflected height the machine
 * leaves the ground, no wheel ever pulls (loads >= 0), and its energy (with
 * the wheel springs) never grows. */
static void wheels_lift_off(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.control = FS_FW_CTRL_TORQUE;
    for (int i = 0; i < 5; i++)
        p.bj[i] = 0.0;
    p.b_z = 0.0; /* no tire damping: energy must then be conserved to integration error */
    p.integrator = FS_FW_INTEGRATOR_FULL; /* RKN's error, not the held M's (models.md F8) */
    finalize(&p);
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    fs_fw_command c;
    fs_fw_command_neutral(&p, &c);
    s.q[0] += 0.15; /* 5 cm above the undeflected tires (rest is ~-0.1 m) */
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    /* Torque mode: constant torques τ do work τ·Δq, a potential −τ·q. */
    double e0 = fs_fw_energy(&p, &m, s.q, s.qd), emax = 0.0;
    for (int i = 0; i < 3; i++)
        e0 -= c.torque[i] * s.q[3 + i];
    int airborne = 0, touched = 0;
    for (int k = 0; k < 1500; k++) {
        fs_fw_step(&p, &s, &c, 1e-3);
        double e = fs_fw_energy(&p, &m, s.q, s.qd);
        for (int i = 0; i < 3; i++)
            e -= c.torque[i] * s.q[3 + i];
        emax = fmax(emax, e - e0);
        double sum = 0;
        for (int i = 0; i < 4; i++) {
            assert_true(s.wheel_load[i] >= 0.0);
            sum += s.wheel_load[i];
        }
        if (sum == 0.0)
            airborne += !touched;
        else
            touched = 1;
    }
    assert_int_equal(s.fault, 0);
    assert_int_equal(s.overturned, 0);
    assert_true(airborne > 10); /* ~ the free fall over 5 cm: 0.1 s */
    assert_true(touched);
    /* RK4 at 1 ms against a 25 rad/s tire: the error stays far below 1 J on
     * a ~3e5 J scale (the energy it would gain from a pulling wheel is
     * ½ k δ² ~ 1e3 J). */
    assert_true(emax < 0.5);
}

/* Static tip-over on a side slope, by hand: a rigid machine (tires 1000x
 * stiffer) with the arm swung to the downhill side tips about its downhill
 * wheel line when tan β* = d / H, d the COM's distance from that line and H
 * its height above the ground, both in the base frame. The force–angle
 * measure of that edge is then β* − β: tested at β* − 5° and β* − 1°, and
 * past β* the machine ends overturned. Tolerance 0.05°: the stiff tires
 * still deflect ~0.1 mm (1e-4 m / 3 m = 2e-3°) and the measure's minimum
 * edge is that one by a wide margin. The bogies are locked (bogies = 0):
 * the rigid box of the hand computation (free bogies: bogies_tip_on_slope). */
static fs_fw_params tip_params(double slope)
{
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.bogies = 0;
    p.variant = FS_FW_6DOF;
    p.control = FS_FW_CTRL_TORQUE;
    p.tool_contact = 0;
    p.k_z *= 1000, p.k_roll *= 1000, p.k_pitch *= 1000;
    p.b_z *= 100, p.b_roll *= 100, p.b_pitch *= 100; /* ζ 0.035 -> ~0.1 */
    p.q0[0] = -90 * D2R, p.q0[1] = 30 * D2R, p.q0[2] = -80 * D2R;
    p.tip_load = 1290; /* pin + head lumped at the tip (Sec 5.2.2) */
    p.terrain.kind = FS_FW_GROUND_PLANE;
    p.terrain.slope = slope;
    p.terrain.heading = 90 * D2R; /* ascending to +y: the arm side (−y) is downhill */
    finalize(&p);
    return p;
}

static double tip_slope_by_hand(void)
{
    fs_fw_params p = tip_params(0.0);
    const double q[6] = {0, 0, 0, p.q0[0], p.q0[1], p.q0[2]};
    double c[3];
    com_of(&p, q, p.tip_load, c);
    const double d = c[1] + L_ROLL / 2, H = c[2] + 1.2;
    return atan2(d, H);
}

static void static_tipover_on_slope(void **st)
{
    (void)st;
    const double bstar = tip_slope_by_hand();
    print_message("tip-over slope by hand: %.3f deg\n", bstar / D2R);
    assert_true(bstar > 15 * D2R && bstar < 45 * D2R); /* a sane configuration */
    const double margins[2] = {5 * D2R, 1 * D2R};
    for (int k = 0; k < 2; k++) {
        fs_fw_params p = tip_params(bstar - margins[k]);
        fs_fw_state s;
        fs_fw_state_init(&p, &s);
        fs_fw_command c;
        fs_fw_command_neutral(&p, &c);
        for (int i = 0; i < 500; i++)
            fs_fw_step(&p, &s, &c, 1e-3);
        print_message("slope %.3f deg: measure %.4f deg (by hand %.4f)\n",
                      (bstar - margins[k]) / D2R, s.stability / D2R, margins[k] / D2R);
        assert_int_equal(s.overturned, 0);
        assert_close_abs(s.stability / D2R, margins[k] / D2R, 0.05);
        /* the uphill wheels still carry */
        assert_true(s.wheel_load[0] > 0 && s.wheel_load[1] > 0);
    }
    {
        /* Past it: no static equilibrium; stepping ends overturned. */
        fs_fw_params p = tip_params(bstar + 1 * D2R);
        fs_fw_state s;
        fs_fw_state_init(&p, &s);
        fs_fw_command c;
        fs_fw_command_neutral(&p, &c);
        for (int i = 0; i < 5000 && !s.overturned; i++)
            fs_fw_step(&p, &s, &c, 1e-3);
        assert_int_equal(s.overturned, 1);
        /* Frozen: further steps change nothing but time; a reset restores. */
        fs_fw_state frozen = s;
        fs_fw_step(&p, &s, &c, 1e-3);
        assert_memory_equal(s.q, frozen.q, sizeof s.q);
        c.reset++;
        fs_fw_step(&p, &s, &c, 1e-3);
        assert_int_equal(s.steps, 1);
    }
}

/* The load at a given reach: on level ground, with the arm swung to the
 * side, a tree at the tip tips the rigid machine when the COM reaches the
 * wheel line y = −l_roll/2: M c_y + m y_tip = −(M + m) l_roll/2. The tree is
 * ramped slowly in set-point mode (the controller's feed-forward follows the
 * load); the machine must overturn within 0.5% of that mass (the stiff tires roll it by ~1e-4 rad;
 * the slow ramp adds no inertia to speak of), stay upright below it, and count a stability warning
 * on the way. */
static void tree_at_reach_tips(void **st)
{
    (void)st;
    fs_fw_params p = tip_params(0.0);
    p.control = FS_FW_CTRL_SETPOINT;
    p.terrain.kind = FS_FW_GROUND_LEVEL;
    p.qd[0] = p.q0[0], p.qd[1] = p.q0[1], p.qd[2] = p.q0[2];
    finalize(&p);
    const double q[6] = {0, 0, 0, p.q0[0], p.q0[1], p.q0[2]};
    double c[3];
    com_of(&p, q, p.tip_load, c);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    double r[FS_CHAIN_MAX_LINKS + 2][9], pos[FS_CHAIN_MAX_LINKS + 2][3];
    fs_fw_body_poses(&m, q, r, pos);
    const double M = total_mass(&p, p.tip_load), ytip = pos[4][1];
    const double mstar = -M * (c[1] + L_ROLL / 2) / (ytip + L_ROLL / 2);
    assert_true(mstar > 500 && mstar < 20000);
    const double m0 = 0.9 * mstar, rate = 0.01 * mstar; /* kg/s */
    p.tree_mass = m0;                                   /* start at rest with it */
    finalize(&p);
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    fs_fw_command cmd;
    fs_fw_command_neutral(&p, &cmd);
    double tipped_at = -1;
    for (int k = 0; k < 200000 && tipped_at < 0; k++) {
        cmd.tree_mass = m0 + rate * k * 1e-3;
        fs_fw_step(&p, &s, &cmd, 1e-3);
        if (s.overturned)
            tipped_at = cmd.tree_mass;
        else if (cmd.tree_mass < 0.995 * mstar && !(s.stability > 0.0))
            fail_msg("stability %g at tree %g kg (m* %g), t %g, loads %g %g %g %g", s.stability,
                     cmd.tree_mass, mstar, s.t, s.wheel_load[0], s.wheel_load[1], s.wheel_load[2],
                     s.wheel_load[3]);
    }
    assert_true(tipped_at > 0);
    print_message("tipped at a %.1f kg tree (by hand %.1f kg)\n", tipped_at, mstar);
    assert_close_rel(tipped_at, mstar, 0.005, 1);
    assert_true(s.stability_warnings >= 1);
}

/* Placed anywhere on a slope the machine settles to its static equilibrium:
 * perturbed, it returns; at rest the wheel loads balance the weight and
 * their centre of pressure lies under the centre of mass. */
static void settles_on_slope(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.control = FS_FW_CTRL_HYDRAULIC; /* valves closed hold the arm */
    p.b_z *= 10; /* ζ 0.35 instead of the drop test's 0.035: settled in 30 s, not 5 min */
    p.terrain.kind = FS_FW_GROUND_PLANE;
    p.terrain.slope = 12 * D2R;
    p.terrain.heading = 40 * D2R;
    p.terrain.place_x = 30, p.terrain.place_y = -12, p.terrain.place_yaw = 75 * D2R;
    finalize(&p);
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    const double W = total_mass(&p, 0.0) * p.g;
    double sum = 0, cop[2] = {0, 0}, P[4][3], c[3];
    wheel_points(s.q, 1.2, P);
    for (int i = 0; i < 4; i++) {
        sum += s.wheel_load[i];
        cop[0] += s.wheel_load[i] * P[i][0], cop[1] += s.wheel_load[i] * P[i][1];
    }
    com_of(&p, s.q, 0.0, c);
    assert_close_rel(sum, W, 1e-9, 1);
    assert_close_abs(cop[0] / sum, c[0], 1e-7);
    assert_close_abs(cop[1] / sum, c[1], 1e-7);
    /* On the slope: roll and pitch follow the ground (12° at 40° − 75°). */
    const double g = tan(p.terrain.slope);
    const double gx = g * cos(p.terrain.heading - p.terrain.place_yaw);
    const double gy = g * sin(p.terrain.heading - p.terrain.place_yaw);
    assert_close_abs(s.q[1], asin(gy / sqrt(1 + gx * gx + gy * gy)), 0.05);
    assert_close_abs(s.q[2], atan(-gx), 0.05);
    fs_fw_state rest = s;
    s.q[0] += 0.03, s.q[1] += 0.02, s.qd[2] = 0.05;
    fs_fw_command c0;
    fs_fw_command_neutral(&p, &c0);
    for (int k = 0; k < 30000; k++)
        fs_fw_step(&p, &s, &c0, 1e-3);
    assert_int_equal(s.fault | (int)s.overturned, 0);
    /* Back to rest: the arm barely moves (closed valves, stiff oil), the base
     * returns to the static equilibrium of the arm where it now is. */
    double q[8];
    memcpy(q, s.q, sizeof q);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    assert_int_equal(fs_fw_static_equilibrium(&p, &m, 1, q), 0);
    for (int i = 0; i < 3; i++)
        assert_close_abs(s.q[i], q[i], 1e-5);
    for (int i = 3; i < 6; i++)
        assert_close_abs(s.q[i], rest.q[i], 5e-3);
}

/* A height field sampled from a plane is that plane: bilinear interpolation
 * is exact on planes, so the machine's equilibrium is the same. The PGM
 * reader gives the same grid. */
static void grid_equals_plane(void **st)
{
    (void)st;
    const double slope = 8 * D2R, heading = -30 * D2R, cell = 2.0;
    const double gX = tan(slope) * cos(heading), gY = tan(slope) * sin(heading);
    char csv[64 * 64 * 12];
    size_t len = 0;
    for (int j = 0; j < 20; j++) {
        for (int i = 0; i < 20; i++)
            len += (size_t)snprintf(csv + len, sizeof csv - len, "%s%.9f", i ? "," : "",
                                    5.0 + gX * i * cell + gY * j * cell);
        csv[len++] = '\n';
    }
    csv[len] = '\0';
    fs_fw_params pg, pp;
    char err[200];
    fs_fw_params_default(&pg);
    assert_int_equal(fs_fw_params_set(&pg, "terrain_grid", 0, csv, err, sizeof err), 0);
    assert_int_equal(fs_fw_params_set(&pg, "terrain_cell", cell, NULL, err, sizeof err), 0);
    pg.terrain.place_x = 17.3, pg.terrain.place_y = 21.1, pg.terrain.place_yaw = 0.4;
    finalize(&pg);
    assert_int_equal(pg.terrain.nx, 20);
    fs_fw_params_default(&pp);
    pp.terrain.kind = FS_FW_GROUND_PLANE, pp.terrain.slope = slope, pp.terrain.heading = heading;
    pp.terrain.place_yaw = 0.4;
    finalize(&pp);
    fs_fw_state sg, sp;
    fs_fw_state_init(&pg, &sg);
    fs_fw_state_init(&pp, &sp);
    for (int i = 0; i < 8; i++)
        assert_close_abs(sg.q[i], sp.q[i], 1e-7); /* float storage of the grid */

    /* PGM P2: grey levels × terrain_scale. */
    char path[] = "/tmp/fw_terrain_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fprintf(f, "P2\n# a ramp\n3 2\n255\n0 10 20\n5 15 25\n");
    fclose(f);
    fs_fw_terrain t;
    memset(&t, 0, sizeof t);
    t.scale = 0.1, t.cell = 1.0;
    assert_int_equal(fs_fw_terrain_load_file(&t, path, err, sizeof err), 0);
    unlink(path);
    assert_int_equal(t.nx, 3);
    assert_int_equal(t.ny, 2);
    assert_int_equal(t.kind, FS_FW_GROUND_GRID);
    assert_int_equal(fs_fw_terrain_finalize(&t, err, sizeof err), 0);
    double h, hx, hy;
    t.h0 = 0.0; /* heights relative to nothing: read them raw */
    fs_fw_terrain_height(&t, 1.5, 0.5, &h, &hx, &hy);
    assert_close_abs(h, 0.1 * (10 + 20 + 15 + 25) / 4.0, 1e-6);
    assert_close_abs(hx, 1.0, 1e-6); /* 10 levels per cell × 0.1 m */
    assert_close_abs(hy, 0.5, 1e-6);

    /* Hostile text: ragged rows, garbage, too many nodes. */
    assert_int_equal(fs_fw_params_set(&pg, "terrain_grid", 0, "1,2\n3", err, sizeof err), -1);
    assert_int_equal(fs_fw_params_set(&pg, "terrain_grid", 0, "1,x", err, sizeof err), -1);
    assert_int_equal(fs_fw_params_set(&pg, "terrain_grid", 0, "", err, sizeof err), -1);
    char *big = malloc(70 * 4 + 1);
    for (int i = 0; i < 70; i++)
        memcpy(big + 2 * i, "1,", 2);
    big[139] = '\0';
    assert_int_equal(fs_fw_params_set(&pg, "terrain_grid", 0, big, err, sizeof err), -1);
    free(big);
    fs_fw_params_default(&pg);
    assert_int_equal(fs_fw_params_set(&pg, "ground", 0, "grid", err, sizeof err), 0);
    assert_int_equal(fs_fw_params_finalize(&pg, err, sizeof err), -1);
}

/* Tool contact, energy: a fixed-base crane held by constant torques (its
 * static ones) releases its head from 60° off plumb; the head swings into
 * the ground and slides on it. Kinetic + gravity + contact-spring energy,
 * minus the work potential τ·q of the constant torques, never grows: the
 * contact's damping and friction only take energy out. */
static void tool_contact_energy(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.variant = FS_FW_5DOF;
    p.control = FS_FW_CTRL_TORQUE;
    p.bj[3] = p.bj[4] = 0.0;
    p.q0[1] = 52 * D2R, p.q0[2] = -110 * D2R, p.q0_pin_hanging = 0;
    p.q0[3] = -(90 - 52 + 110) * D2R + 60 * D2R; /* plumb is −(90° + q2 + q3) (Eq. 6.24) */
    p.integrator = FS_FW_INTEGRATOR_FULL;        /* energy to RKN's error (docs/models.md F8) */
    finalize(&p);
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    fs_fw_command c;
    fs_fw_command_neutral(&p, &c);
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    double emin = 1e300, rise = 0.0;
    int touched = 0;
    for (int k = 0; k < 3000; k++) {
        fs_fw_step(&p, &s, &c, 1e-3);
        double e = fs_fw_energy(&p, &m, s.q, s.qd);
        for (int i = 0; i < 3; i++)
            e -= c.torque[i] * s.q[i];
        rise = fmax(rise, e - emin);
        emin = fmin(emin, e);
        touched |= s.tool_force[2] > 0;
    }
    assert_int_equal(s.fault, 0);
    assert_true(touched);
    /* RK4 at 1 ms on a 2e6 N/m contact: round-off and truncation only */
    assert_true(rise < 1e-2);
}

/* Tool contact, penetration: in hydraulic mode the operator lowers the boom
 * until the head lands and keeps pushing. The head stops at the ground: its
 * penetration is the contact's own compression, F_n / k_g at rest (the
 * damping term gone), a few cm under the full cylinder force, never more
 * than 0.1 m; friction holds it within μ F_n. */
static void tool_contact_stops_head(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.variant = FS_FW_5DOF;
    p.control = FS_FW_CTRL_HYDRAULIC;
    finalize(&p);
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    fs_fw_command c;
    fs_fw_command_neutral(&p, &c);
    c.axis[1] = -0.6; /* boom down */
    double pmax = 0.0;
    for (int k = 0; k < 15000; k++) {
        if (k == 12000)
            c.axis[1] = 0.0; /* let go: the valve closes, the load stays */
        fs_fw_step(&p, &s, &c, 1e-3);
        pmax = fmax(pmax, s.tool_pen);
    }
    assert_int_equal(s.fault, 0);
    fs_fw_obs o;
    fs_fw_observe(&p, &s, &o);
    assert_true(o.tool_force[2] > 5000.0);
    assert_true(pmax > 0.0 && pmax < 0.1);
    assert_close_rel(o.tool_force[2], p.tool_k * s.tool_pen, 0.02, 1);
    const double ft = sqrt(o.tool_force[0] * o.tool_force[0] + o.tool_force[1] * o.tool_force[1]);
    assert_true(ft <= p.tool_mu * o.tool_force[2] * 1.0001);
}

/* Far from the margin the measure is refreshed every stability_every steps:
 * it agrees with the every-step measure (the inertial terms over 10 ms
 * instead of 1 ms of a machine nearly at rest), and near the margin both
 * evaluate every step. */
static void stability_refresh_rate(void **st)
{
    (void)st;
    double theta[2];
    for (int k = 0; k < 2; k++) {
        fs_fw_params p;
        fs_fw_params_default(&p);
        p.stability_every = k ? 10 : 1;
        finalize(&p);
        fs_fw_state s;
        fs_fw_state_init(&p, &s);
        fs_fw_command c;
        fs_fw_command_neutral(&p, &c);
        for (int i = 0; i < 1000; i++)
            fs_fw_step(&p, &s, &c, 1e-3);
        theta[k] = s.stability;
    }
    assert_true(theta[0] > 0.45); /* far from the margin: the slow refresh applies */
    assert_close_abs(theta[1], theta[0], 1e-4);
}

/* Same inputs, same bits: the contact path is deterministic. */
static void deterministic_on_terrain(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.terrain.kind = FS_FW_GROUND_PLANE, p.terrain.slope = 0.2, p.terrain.heading = 1.0;
    finalize(&p);
    fs_fw_state a, b;
    fs_fw_state_init(&p, &a);
    fs_fw_state_init(&p, &b);
    fs_fw_command c;
    fs_fw_command_neutral(&p, &c);
    c.axis[0] = 0.7, c.axis[1] = -0.5;
    for (int k = 0; k < 3000; k++) {
        fs_fw_step(&p, &a, &c, 1e-3);
        fs_fw_step(&p, &b, &c, 1e-3);
    }
    assert_memory_equal(&a, &b, sizeof a);
    assert_true(a.q[3] != 0.0);
}

/* --- bogies (fw_contact.h) ------------------------------------------------ */

/* A 10 x 10 m height field (0.5 m cells) with the machine at its middle and
 * a flat block `step` high under the front-left wheel only: nodes
 * x, y ∈ [1, 2] m of the machine frame, so every wheel point (±1.524,
 * ±1.562) stands on a flat patch. */
static void step_terrain(fs_fw_params *p, double step)
{
    char csv[21 * 21 * 16];
    size_t len = 0;
    for (int j = 0; j <= 20; j++) {
        for (int i = 0; i <= 20; i++)
            len += (size_t)snprintf(csv + len, sizeof csv - len, "%s%g", i ? "," : "",
                                    (i >= 12 && i <= 14 && j >= 12 && j <= 14) ? step : 0.0);
        csv[len++] = '\n';
    }
    csv[len] = '\0';
    char err[200];
    assert_int_equal(fs_fw_params_set(p, "terrain_grid", 0, csv, err, sizeof err), 0);
    assert_int_equal(fs_fw_params_set(p, "terrain_cell", 0.5, NULL, err, sizeof err), 0);
    p->terrain.place_x = 5.0, p->terrain.place_y = 5.0;
}

/* Wheel loads by statics of a rigid body on four vertical supports at P:
 * Σ F = W, Σ F x = W c_x, Σ F y = W c_y and, for the counter-rotating
 * bogies, equal diagonals F_FL + F_RR = F_RL + F_FR (the link's moment
 * balance, Sec. 2.2.1). */
static void statics_loads(double W, const double c[3], double P[4][3], double F[4])
{
    double A[16], b[4] = {W, W * c[0], W * c[1], 0.0};
    for (int i = 0; i < 4; i++) {
        A[i] = 1.0;
        A[4 + i] = P[i][0];
        A[8 + i] = P[i][1];
        A[12 + i] = (i == 0 || i == 2) ? 1.0 : -1.0;
    }
    assert_int_equal(fs_lu_solve(4, A, b, F), 0);
}

/* A bogie on a step: the front-left wheel stands on a 0.1 m block. With
 * the bogies free the linkage takes the step up — the warp, by hand, is
 * w = −Δ/4 (Δ e_FL = Δ/4 [(1,1,1,1) + s_x + s_y + s_w]: the first three
 * parts move the platform, the last the bogies) — and the loads are those
 * of the statics above at the new pose: the block loads the wheel on it no
 * more than level ground would. Locked (bogies = 0), the platform cannot
 * take the warp part: each wheel's deflection changes by s_i Δ/4, so its
 * load by s_i k Δ/4 from the free machine's (k = k_z/4, Table 4.3). */
static void bogie_on_step(void **st)
{
    (void)st;
    const double step = 0.1;
    fs_fw_params level, p;
    fs_fw_params_default(&level);
    level.control = FS_FW_CTRL_SETPOINT;
    level.tool_contact = 0;
    p = level;
    finalize(&level);
    step_terrain(&p, step);
    finalize(&p);
    fs_fw_state s0, s;
    fs_fw_state_init(&level, &s0);
    fs_fw_state_init(&p, &s);
    const double W = total_mass(&p, 0.0) * p.g;
    print_message("bogie warp on a %.2f m step: %.6f m (by hand %.6f), phi %.4f rad\n", step,
                  s.bogie_warp, -step / 4, asin(s.bogie_warp / (L_PITCH / 2)));
    assert_close_abs(s.bogie_warp, -step / 4, 1e-4);
    assert_int_equal(s.bogie_stop, 0);
    assert_close_abs(s0.bogie_warp, 0.0, 1e-12);
    /* the platform rises by the common part Δ/4 (its tilt ~0.03 rad moves the
     * COM-frame origin by ~1e-4 m against the wheels) */
    assert_close_abs(s.q[0] - s0.q[0], step / 4, 2e-4);
    double c[3], P[4][3], F[4], sum = 0.0;
    com_of(&p, s.q, 0.0, c);
    wheel_points(s.q, 1.2, P);
    {
        /* the wheels' warp shift along the base z axis, −s_i w ĉ */
        const double cx = cos(s.q[1]), sx = sin(s.q[1]), cy = cos(s.q[2]), sy = sin(s.q[2]);
        const double ch[3] = {sy * cx, -sx, cy * cx}, sw[4] = {1, -1, 1, -1};
        for (int i = 0; i < 4; i++)
            for (int r = 0; r < 3; r++)
                P[i][r] -= sw[i] * (-step / 4) * ch[r];
    }
    statics_loads(W, c, P, F);
    for (int i = 0; i < 4; i++) {
        assert_close_rel(s.wheel_load[i], F[i], 1e-4, 1);
        sum += s.wheel_load[i];
    }
    assert_close_rel(sum, W, 1e-9, 1);
    /* Locked bogies on the same step. */
    fs_fw_params pl = p;
    pl.bogies = 0;
    finalize(&pl);
    fs_fw_state sl;
    fs_fw_state_init(&pl, &sl);
    const double k = p.k_z / 4.0, sw[4] = {1, -1, 1, -1};
    for (int i = 0; i < 4; i++) {
        print_message("wheel %d: free %.1f N, locked %.1f N (free + s k step/4 = %.1f N)\n", i,
                      s.wheel_load[i], sl.wheel_load[i], s.wheel_load[i] + sw[i] * k * step / 4);
        assert_close_rel(sl.wheel_load[i], s.wheel_load[i] + sw[i] * k * step / 4, 2e-3, 1);
    }
}

/* Energy on uneven ground: without tire damping and joint friction, the
 * machine dropped 5 cm onto the step (all wheels off, then touching down
 * one after another with the bogies swinging) keeps its energy — kinetic +
 * gravity + wheel springs at the balanced warp — to integration error: the
 * quasi-static bogie is the minimum of the springs' energy over the warp,
 * so its forces are that energy's gradient (no work from the linkage). */
static void bogie_energy_on_step(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.control = FS_FW_CTRL_TORQUE;
    p.tool_contact = 0;
    for (int i = 0; i < 5; i++)
        p.bj[i] = 0.0;
    p.b_z = 0.0;
    p.integrator = FS_FW_INTEGRATOR_FULL; /* energy to RKN's error (docs/models.md F8) */
    step_terrain(&p, 0.1);
    finalize(&p);
    fs_fw_state s;
    fs_fw_state_init(&p, &s);
    fs_fw_command c;
    fs_fw_command_neutral(&p, &c);
    s.q[0] += 0.15, s.q[1] += 0.01;
    fs_fw_mech m;
    fs_fw_mech_build(&p, 0.0, &m);
    double e0 = fs_fw_energy(&p, &m, s.q, s.qd), emax = 0.0, wmin = 0.0, wmax = 0.0;
    for (int i = 0; i < 3; i++)
        e0 -= c.torque[i] * s.q[3 + i];
    int airborne = 0;
    for (int k = 0; k < 1500; k++) {
        fs_fw_step(&p, &s, &c, 1e-3);
        double e = fs_fw_energy(&p, &m, s.q, s.qd);
        for (int i = 0; i < 3; i++)
            e -= c.torque[i] * s.q[3 + i];
        emax = fmax(emax, fabs(e - e0));
        airborne += s.wheel_load[0] + s.wheel_load[1] + s.wheel_load[2] + s.wheel_load[3] == 0.0;
        wmin = fmin(wmin, s.bogie_warp), wmax = fmax(wmax, s.bogie_warp);
    }
    print_message("energy drift %.3g J over 1.5 s; warp %.4f .. %.4f m\n", emax, wmin, wmax);
    assert_int_equal(s.fault | (int)s.overturned, 0);
    assert_true(airborne > 10);
    assert_true(wmin < -0.02); /* the bogies took the step */
    assert_true(emax < 0.5);   /* as wheels_lift_off: RK4 at 1 ms, ~3e5 J scale */
}

/* Free bogies on a side slope: every wheel stays loaded only while the
 * projected COM is inside the rhombus through the bogie pivots (0, ±l_roll/2)
 * and the axle middles (±l_pitch/2, 0) (fw_stability.c), i.e. on the
 * downhill side |c_x'|/(l_pitch/2) + |c_y'|/(l_roll/2) <= 1 with the COM
 * projected along gravity onto the wheels' plane, c_y' = c_y − (c_z + H) tan β:
 *   tan β_b = (c_y + (l_roll/2)(1 − |c_x|/(l_pitch/2))) / (c_z + H),
 * below the locked machine's tan β* = (c_y + l_roll/2)/(c_z + H) when the
 * COM is off the middle in x — here with the arm swung 60° to the downhill
 * side. The measure crosses zero there: at β_b − 0.3° it is positive with
 * all four wheels loaded; at β_b + 0.3° the uphill wheel at the far end from
 * the COM (statics: the smallest of W/4 (1 ± c_x/a ± c_y/h)) unloads first
 * (already in the start's equilibrium, which then rests on three wheels
 * against the bogie stop) and the machine goes over. ±0.3°: the stiff tires still tilt the
 * platform by ~2e-3° and the arm by less. */
static void bogies_tip_on_slope(void **st)
{
    (void)st;
    fs_fw_params p0 = tip_params(0.0);
    p0.q0[0] = -60 * D2R;
    finalize(&p0);
    const double q[6] = {0, 0, 0, p0.q0[0], p0.q0[1], p0.q0[2]};
    double c[3];
    com_of(&p0, q, p0.tip_load, c);
    const double H = c[2] + 1.2, a = L_PITCH / 2, h = L_ROLL / 2;
    const double bb = atan2(c[1] + h * (1 - fabs(c[0]) / a), H), bstar = atan2(c[1] + h, H);
    print_message("free bogies: first wheel unloads at %.3f deg (locked machine tips at %.3f)\n",
                  bb / D2R, bstar / D2R);
    assert_true(bstar - bb > 1.0 * D2R); /* the COM sits off the middle in x */
    const int far = c[0] > 0 ? 1 : 0;    /* RL when the COM is forward, else FL */
    for (int side = -1; side <= 1; side += 2) {
        fs_fw_params p = p0;
        p.bogies = 1;
        p.terrain.slope = bb + side * 0.3 * D2R;
        finalize(&p);
        fs_fw_state s;
        fs_fw_state_init(&p, &s);
        fs_fw_command cmd;
        fs_fw_command_neutral(&p, &cmd);
        int lifted = -1;
        double theta0 = s.stability;
        for (int i = 0; i < 2000 && lifted < 0 && !s.overturned; i++) {
            fs_fw_step(&p, &s, &cmd, 1e-3);
            for (int w = 0; w < 4 && lifted < 0; w++)
                if (!(s.wheel_load[w] > 0.0))
                    lifted = w;
        }
        print_message("slope %.3f deg: measure at rest %.4f deg, first lifted wheel %d (by hand "
                      "%d), warp %.4f m\n",
                      p.terrain.slope / D2R, theta0 / D2R, lifted, side > 0 ? far : -1,
                      s.bogie_warp);
        if (side < 0) {
            assert_true(theta0 > 0.0 && s.stability > 0.0);
            assert_int_equal(lifted, -1);
            assert_int_equal(s.bogie_stop, 0);
        } else {
            assert_int_equal(lifted, far);
            /* The platform then rolls about the rhombus edge, the bogies
             * swing (the linkage cannot hold the moment), and it goes over
             * before they reach their stop — where the locked machine, 8°
             * from its own limit, stands. */
            for (int i = 0; i < 3000 && !s.overturned; i++)
                fs_fw_step(&p, &s, &cmd, 1e-3);
            print_message("after the lurch: warp %.3f m, overturned %u\n", s.bogie_warp,
                          s.overturned);
            assert_int_equal(s.overturned, 1);
            p.bogies = 0;
            finalize(&p);
            fs_fw_state_init(&p, &s);
            for (int i = 0; i < 3000; i++)
                fs_fw_step(&p, &s, &cmd, 1e-3);
            assert_int_equal(s.overturned, 0);
            assert_true(s.stability > 0.0);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(level_ground_static_loads), cmocka_unit_test(wheels_linearise_to_lumped),
        cmocka_unit_test(wheels_lift_off),           cmocka_unit_test(static_tipover_on_slope),
        cmocka_unit_test(tree_at_reach_tips),        cmocka_unit_test(settles_on_slope),
        cmocka_unit_test(grid_equals_plane),         cmocka_unit_test(tool_contact_energy),
        cmocka_unit_test(tool_contact_stops_head),   cmocka_unit_test(stability_refresh_rate),
        cmocka_unit_test(deterministic_on_terrain),  cmocka_unit_test(bogie_on_step),
        cmocka_unit_test(bogie_energy_on_step),      cmocka_unit_test(bogies_tip_on_slope),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
