/* fw_params.c — defaults ("Set A" of docs/models.md F2), set-by-name, validation.
 *
 * Every number is from the thesis (cited by table/section) unless marked
 * [P] (a proposed default: the thesis gives no value) or FITTED (docs/models.md F2). */
#include "fw_params.h"

#include "fw_contact.h"
#include "fw_dynamics.h"
#include "fw_hydraulics.h"
#include "fw_kinematics.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define D2R (M_PI / 180.0)
#define BAR 1.0e5

static double circle_area(double d)
{
    return M_PI * d * d / 4.0;
}

void fs_fw_params_default(fs_fw_params *p)
{
    memset(p, 0, sizeof *p);
    /* Scenario. The complete model in the recommended (exact) base mode,
     * driven by an operator's joystick: the training-simulator use. */
    p->variant = FS_FW_8DOF;
    p->base_mode = FS_FW_BASE_EXACT;
    p->control = FS_FW_CTRL_JOYSTICK;
    /* M and V + G once per step at the predicted mid-step state (hydraulic
     * mode: M only): ~30 % fewer instructions per 8-dof step than the
     * thesis's integrator (`full`), within the accuracy budget of
     * docs/models.md F8; the validation cases that need `full` ask for it. */
    p->integrator = FS_FW_INTEGRATOR_MIDSTEP;
    p->limits = 1;
    p->tip_load = 0.0;
    p->tree_mass = 0.0;
    /* Start: a ready pose clear of the ground [P] — boom up 60°, stick
     * folded to −110°, pin and head hanging, grapple ~0.4 m above level
     * ground. (Table 6.2's q0 = (0, 0, 0, −90°, 0) puts the hanging head
     * 1.2 m below the ground once the stick is held inside its cylinder's
     * range; the validation cases set it explicitly.) Desired
     * configuration: Table 6.2. */
    p->q0[0] = 0.0, p->q0[1] = 60.0 * D2R, p->q0[2] = -110.0 * D2R, p->q0[3] = -40.0 * D2R;
    p->q0[4] = 0.0;
    p->q0_pin_hanging = 1;
    p->qd[0] = 10.0 * D2R, p->qd[1] = -10.0 * D2R, p->qd[2] = -10.0 * D2R;

    /* Geometry, Tables 2.1 and 3.1 (long stick). */
    p->d1 = 0.786, p->l1 = 0.153, p->l2 = 4.118, p->l3 = 4.229, p->l4 = 0.24, p->l5 = 2.0;
    p->p01[0] = 0.0, p->p01[1] = 0.0, p->p01[2] = 1.2; /* [P] "from AutoCAD", not printed */
    p->g = 9.81;                                       /* Eq. 4.15 */

    /* Masses: swing [P], boom Sec 4.1, stick and pin FITTED, head Sec 5.2.3. */
    const double m[5] = {450.0, 635.0, 432.0, 335.0, 955.0};
    const double com[5][3] = {
        {0.0, 0.0, -0.30},                                     /* [P] */
        {1.994 * cos(4.1 * D2R), 1.994 * sin(4.1 * D2R), 0.0}, /* Table 5.1 lb, φb */
        {1.249 * cos(6.3 * D2R), 1.249 * sin(6.3 * D2R), 0.0}, /* Table 5.1 ls, φs */
        {0.12, 0.0, 0.0},                                      /* [P] mid-pin */
        {1.96, 0.0, 0.0},                                      /* FITTED */
    };
    /* Table 4.1 (Ixx, Iyy, Izz, Ixy, Iyz, Ixz). The swing's Ixz is printed "5";
     * we read 0.5 with the reference script (lost decimal point; negligible). */
    const double in[5][6] = {
        {52, 53, 56, 0.01, 0.02, 0.5},    {17, 926, 929, 0.36, -0.09, -0.70},
        {16, 816, 826, 0.32, 0.14, 0.51}, {0, 3.28, 3.28, 0, 0, 0},
        {0, 1265, 1265, 0, 0, 0},
    };
    double sum = 0.0;
    for (int i = 0; i < 5; i++) {
        p->m[i] = m[i];
        sum += m[i];
        for (int k = 0; k < 3; k++)
            p->com[i][k] = com[i][k];
        for (int k = 0; k < 6; k++)
            p->inertia[i][k] = in[i][k];
    }
    p->m0 = 20480.0 - sum; /* FITTED: total 20 480 kg <-> bounce -0.104 m */
    p->i0[0] = 17700.0, p->i0[1] = 56300.0, p->i0[2] = 67400.0; /* [P] 6 x 3.1 x 1.5 m box */
    p->bj[3] = 1500.0, p->bj[4] = 1500.0;                       /* Table 6.2 */

    /* Tires, Tables 4.3 and 4.4. */
    p->k_z = 1931785.0, p->k_roll = 4713255.0, p->k_pitch = 4486718.0;
    p->b_z = 5360.0, p->b_roll = 13080.0, p->b_pitch = 12450.0;

    /* Ground and contacts: not in the thesis (its base stands on a lumped
     * two-way spring, Sec 3.3); all [P] except what the wheels inherit from
     * Tables 4.3/4.4 (fw_contact.h). */
    p->bogie_b = 0.946;     /* Sec. 2.2.1 */
    p->bogie_link = 0.40;   /* [P] side link, not given (Sec. 2.2.1) */
    p->bogie_radius = 0.25; /* [P] bogie pivot to side-link hinge, not given */
    p->bogies = 1;          /* Sec. 2.2.1: the machine's bogies counter-rotate */
    p->bogie_phi_max = 0.2; /* [P] ±11.5°: a wheel rises or drops 0.30 m against the platform */
    p->contact = FS_FW_CONTACT_WHEELS;
    p->tool_contact = 1;
    p->wheel_depth = 1.2; /* [P] base COM 1.2 m above the ground (6 x 3.1 x 1.5 m box on
                             ~0.6 m wheel radius) */
    p->terrain.kind = FS_FW_GROUND_LEVEL;
    p->terrain.cell = 1.0;    /* [P] */
    p->terrain.scale = 0.05;  /* [P] PGM: 5 cm per grey level */
    p->tool_k = 2.0e6;        /* [P] the crane pressing its head down with ~30 kN sinks 1.5 cm */
    p->tool_b = 2.0e4;        /* [P] ζ ≈ 0.2 against the ~1 t head; RK4-stable at h = 10 ms
                                 (ω h ≈ 0.8, b h / m ≈ 0.7 for ~300 kg at the grapple) */
    p->tool_mu = 0.6;         /* [P] steel on soil */
    p->tool_v_slip = 0.01;    /* [P] */
    p->stability_warn = 0.15; /* [P] ~9° of force angle left */
    p->overturn_angle = 1.2;  /* [P] ~69°: far past any tipping point of this machine */
    p->stability_every = 10;  /* [P] 100 Hz at 1 ms while θ > 3 stability_warn; 1 = every step */

    /* Cylinders, Table 5.1 and Sec 5.1.1–5.1.3. */
    p->l1s = 1.934, p->l2s = 0.884, p->psi_s = 2.5 * D2R;
    p->l1b = 0.563, p->l2b = 1.786, p->psi_b = 0.31 * D2R;
    p->delta =
        50.0 *
        D2R; /* [P] admissible 37.2°–60.4° (thesis Fig. 5.12, Eq. 5.74–5.79, docs/models.md F4) */
    p->xs_min = 1.49, p->xs_max = 2.41;
    p->xb_min = 1.38, p->xb_max = 2.21;
    p->q1_min = -131.21 * D2R, p->q1_max = 94.54 * D2R;

    /* Hydraulics, thesis Sec. 5.2.1–5.3.1, Table 5.1, docs/models.md F2. */
    p->motor_disp = 1.8e-4; /* m³/rev (unit reading (?)) */
    p->gear_ratio = 221.778;
    p->c_valve = 16.41;
    p->k_check = 61.0;
    p->check_valves = 1;
    p->p_supply = 250.0 * BAR;           /* [P] */
    p->line_derate = 0.0;                /* the thesis's optional 10 % is a switch */
    p->bore_b = 0.150, p->rod_b = 0.090; /* [P] */
    p->bore_s = 0.125, p->rod_s = 0.080; /* [P] */
    p->area_b = 0.5 * (2.0 * circle_area(p->bore_b) - circle_area(p->rod_b));
    p->area_s = 0.5 * (2.0 * circle_area(p->bore_s) - circle_area(p->rod_s));
    /* Hydraulic mode (future work in the thesis): all [P]. */
    p->bulk_modulus = 1.0e9; /* mineral oil ~1.4–1.8 GPa, softened by hoses and air */
    p->v_line = 2.0e-3;      /* 2 L per port: ~6 m of 1" hose plus the valve */
    p->leak = 1.0e-14;       /* 0.006 L/min at 100 bar across a piston */
    p->p_tank = 2.0 * BAR;
    p->relief_gain = 1.0e-9;          /* 60 L/min at 10 bar override */
    p->pump_flow_max = 300.0 / 6.0e4; /* [P] 300 L/min: one function alone gets its valve's
                                         full flow (the unloaded boom ~233 L/min), two or three
                                         together share it */
    p->spool_tau = 0.05;
    p->hyd_substep = 1.0e-3; /* stiffest pole ~1300/s (laminar orifice): RK4 stable to 2.1 ms */
    p->stop_k = 5.0e7, p->stop_c = 2.0e6;
    p->stop_k_swing = 5.0e7, p->stop_c_swing = 2.0e6;

    /* Controller, Table 6.2; joystick scaling [P] (docs/models.md F9: not specified). */
    for (int i = 0; i < 3; i++)
        p->zeta[i] = 1.0;
    p->nu[0] = 0.15, p->nu[1] = 0.34, p->nu[2] = 0.34;
    p->rate_max[0] =
        0.25; /* thesis Sec. 5.2–5.3, docs/models.md F5 trajectory peaks at 0.245 rad/s */
    p->rate_max[1] = 0.20, p->rate_max[2] = 0.25;
    p->tip_speed_max = 1.5;
}

/* ------------------------------------------------------------------ names */

typedef struct {
    const char *name;
    size_t offset;
    int count;
    int is_int;
    double lo, hi; /* accepted range (inclusive) */
} param_entry;

#define F(name, lo, hi)                                                                            \
    {                                                                                              \
#name, offsetof(fs_fw_params, name), 1, 0, lo, hi                                          \
    }
#define A(name, n, lo, hi)                                                                         \
    {                                                                                              \
#name, offsetof(fs_fw_params, name), n, 0, lo, hi                                          \
    }
#define I(name, lo, hi)                                                                            \
    {                                                                                              \
#name, offsetof(fs_fw_params, name), 1, 1, lo, hi                                          \
    }
#define N(key, member, lo, hi)                                                                     \
    {                                                                                              \
        key, offsetof(fs_fw_params, member), 1, 0, lo, hi                                          \
    }
#define NI(key, member, lo, hi)                                                                    \
    {                                                                                              \
        key, offsetof(fs_fw_params, member), 1, 1, lo, hi                                          \
    }
#define BIG 1e12

static const param_entry entries[] = {
    I(variant, 3, 8),
    I(base_mode, 0, 1),
    I(control, 0, 3),
    I(limits, 0, 1),
    F(tilt_roll, -1.0, 1.0),
    F(tilt_pitch, -1.0, 1.0),
    F(tip_load, 0, 1e5),
    F(tree_mass, 0, 1e5),
    A(q0, 5, -10, 10),
    I(q0_pin_hanging, 0, 1),
    A(qd, 3, -10, 10),
    F(d1, 0, 100),
    F(l1, 0, 100),
    F(l2, 1e-3, 100),
    F(l3, 1e-3, 100),
    F(l4, 0, 100),
    F(l5, 0, 100),
    A(p01, 3, -100, 100),
    F(g, 0, 100),
    A(m, 5, 0, 1e6),
    A(com, 15, -100, 100),
    A(inertia, 30, -1e7, 1e7),
    F(m0, 1e-3, 1e7),
    A(i0, 3, 1e-3, 1e8),
    A(bj, 5, 0, 1e9),
    F(k_z, 1e-3, BIG),
    F(k_roll, 1e-3, BIG),
    F(k_pitch, 1e-3, BIG),
    F(b_z, 0, BIG),
    F(b_roll, 0, BIG),
    F(b_pitch, 0, BIG),
    F(bogie_b, 1e-3, 10),
    F(bogie_link, 1e-3, 10),
    F(bogie_radius, 1e-3, 10),
    I(bogies, 0, 1),
    F(bogie_phi_max, 0, 1.0),
    NI("contact", contact, 0, 1),
    I(integrator, 0, 3),
    I(tool_contact, 0, 1),
    F(wheel_depth, 0, 10),
    NI("ground", terrain.kind, 0, 2),
    N("terrain_slope", terrain.slope, 0, 1.4),
    N("terrain_heading", terrain.heading, -2 * M_PI, 2 * M_PI),
    N("terrain_cell", terrain.cell, 1e-2, 1e3),
    N("terrain_scale", terrain.scale, 0, 1e2),
    N("place_x", terrain.place_x, -1e5, 1e5),
    N("place_y", terrain.place_y, -1e5, 1e5),
    N("place_yaw", terrain.place_yaw, -2 * M_PI, 2 * M_PI),
    F(tool_k, 0, BIG),
    F(tool_b, 0, BIG),
    F(tool_mu, 0, 10),
    F(tool_v_slip, 1e-6, 10),
    F(stability_warn, 0, 1.6),
    F(overturn_angle, 0.1, 1.5),
    I(stability_every, 1, 1000),
    F(l1s, 1e-3, 100),
    F(l2s, 1e-3, 100),
    F(psi_s, -1, 1),
    F(l1b, 1e-3, 100),
    F(l2b, 1e-3, 100),
    F(psi_b, -1, 1),
    F(delta, -M_PI, M_PI),
    F(xs_min, 1e-3, 100),
    F(xs_max, 1e-3, 100),
    F(xb_min, 1e-3, 100),
    F(xb_max, 1e-3, 100),
    F(q1_min, -2 * M_PI, 2 * M_PI),
    F(q1_max, -2 * M_PI, 2 * M_PI),
    F(motor_disp, 1e-9, 1),
    F(gear_ratio, 1e-3, 1e6),
    F(c_valve, 1e-6, 1e6),
    F(k_check, 1e-6, 1e6),
    I(check_valves, 0, 1),
    F(p_supply, 1e5, 1e9),
    F(line_derate, 0, 0.9),
    F(area_b, 1e-6, 10),
    F(area_s, 1e-6, 10),
    F(bore_b, 1e-3, 10),
    F(rod_b, 0, 10),
    F(bore_s, 1e-3, 10),
    F(rod_s, 0, 10),
    F(bulk_modulus, 1e6, 1e11),
    F(v_line, 1e-6, 10),
    F(leak, 0, 1e-6),
    F(p_tank, 0, 1e7),
    F(relief_gain, 1e-12, 1e-3),
    F(pump_flow_max, 0, 1),
    F(spool_tau, 1e-4, 10),
    F(hyd_substep, 1e-6, 0.1),
    F(stop_k, 0, BIG),
    F(stop_c, 0, BIG),
    F(stop_k_swing, 0, BIG),
    F(stop_c_swing, 0, BIG),
    A(zeta, 3, 1e-3, 100),
    A(nu, 3, 1e-4, 100),
    A(rate_max, 3, 0, 10),
    F(tip_speed_max, 0, 100),
};
#define N_ENTRIES ((int)(sizeof entries / sizeof entries[0]))

int fs_fw_params_count(void)
{
    return N_ENTRIES;
}
const char *fs_fw_params_name(int i)
{
    return (i >= 0 && i < N_ENTRIES) ? entries[i].name : NULL;
}

/* Split "name[3]" into the entry and an index; plain "name" means index 0 of a
 * scalar. Returns the entry or NULL. */
static const param_entry *lookup(const char *key, int *index)
{
    const char *br = strchr(key, '[');
    size_t len = br ? (size_t)(br - key) : strlen(key);
    *index = 0;
    for (int i = 0; i < N_ENTRIES; i++) {
        if (strlen(entries[i].name) != len || strncmp(entries[i].name, key, len) != 0)
            continue;
        if (br) {
            char *end = NULL;
            long k = strtol(br + 1, &end, 10);
            if (end == br + 1 || *end != ']' || end[1] != '\0' || k < 0 || k >= entries[i].count)
                return NULL;
            *index = (int)k;
        } else if (entries[i].count != 1) {
            return NULL;
        }
        return &entries[i];
    }
    return NULL;
}

static int enum_from_text(const char *key, const char *text, int *out)
{
    static const struct {
        const char *key, *text;
        int value;
    } names[] = {
        {"variant", "3dof", 3},       {"variant", "5dof", 5},       {"variant", "6dof", 6},
        {"variant", "8dof", 8},       {"base_mode", "faithful", 0}, {"base_mode", "exact", 1},
        {"control", "setpoint", 0},   {"control", "joystick", 1},   {"control", "hydraulic", 2},
        {"control", "torque", 3},     {"contact", "lumped", 0},     {"contact", "wheels", 1},
        {"ground", "level", 0},       {"integrator", "full", 0},    {"integrator", "held", 1},
        {"integrator", "midstep", 2}, {"integrator", "linear", 3},  {"ground", "plane", 1},
        {"ground", "grid", 2},
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(key, names[i].key) == 0 && strcmp(text, names[i].text) == 0) {
            *out = names[i].value;
            return 0;
        }
    return -1;
}

int fs_fw_params_set(fs_fw_params *p, const char *key, double number, const char *text, char *err,
                     size_t errlen)
{
    if (strcmp(key, "terrain_grid") == 0) {
        /* Heights as CSV text (fw_terrain.h); sets ground = grid. */
        p->finalized = 0;
        if (!text) {
            snprintf(err, errlen, "parameter \"terrain_grid\" takes CSV text");
            return -1;
        }
        if (fs_fw_terrain_parse_csv(&p->terrain, text, err, errlen) != 0)
            return -1;
        p->terrain.kind = FS_FW_GROUND_GRID;
        return 0;
    }
    int index;
    const param_entry *e = lookup(key, &index);
    if (!e) {
        snprintf(err, errlen, "unknown forwarder parameter \"%s\"", key);
        return -1;
    }
    p->finalized = 0;
    if (text) {
        int v;
        if (enum_from_text(key, text, &v) != 0) {
            snprintf(err, errlen, "parameter \"%s\": unknown value \"%s\"", key, text);
            return -1;
        }
        number = v;
    }
    if (!isfinite(number)) {
        snprintf(err, errlen, "parameter \"%s\" is not a finite number", key);
        return -1;
    }
    if (number < e->lo || number > e->hi) {
        snprintf(err, errlen, "parameter \"%s\" = %g is outside [%g, %g]", key, number, e->lo,
                 e->hi);
        return -1;
    }
    char *base = (char *)p + e->offset;
    if (e->is_int) {
        if (number != floor(number)) {
            snprintf(err, errlen, "parameter \"%s\" must be an integer", key);
            return -1;
        }
        ((int *)base)[index] = (int)number;
    } else {
        ((double *)base)[index] = number;
    }
    return 0;
}

int fs_fw_params_get(const fs_fw_params *p, const char *key, double *out)
{
    int index;
    const param_entry *e = lookup(key, &index);
    if (!e)
        return -1;
    const char *base = (const char *)p + e->offset;
    *out = e->is_int ? (double)((const int *)base)[index] : ((const double *)base)[index];
    return 0;
}

int fs_fw_params_finalize(fs_fw_params *p, char *err, size_t errlen)
{
#define FAIL(...)                                                                                  \
    do {                                                                                           \
        snprintf(err, errlen, __VA_ARGS__);                                                        \
        return -1;                                                                                 \
    } while (0)
    /* Until it succeeds, nothing derived below is trusted (the stage
     * functions recompute what finalized params would keep). */
    p->finalized = 0;
    switch (p->variant) {
    case FS_FW_3DOF:
        p->n_arm = 3, p->compliant = 0;
        break;
    case FS_FW_5DOF:
        p->n_arm = 5, p->compliant = 0;
        break;
    case FS_FW_6DOF:
        p->n_arm = 3, p->compliant = 1;
        break;
    case FS_FW_8DOF:
        p->n_arm = 5, p->compliant = 1;
        break;
    default:
        FAIL("variant must be 3, 5, 6 or 8 (dof), got %d", (int)p->variant);
    }
    if (p->base_mode != FS_FW_BASE_FAITHFUL && p->base_mode != FS_FW_BASE_EXACT)
        FAIL("base_mode must be faithful or exact");
    if (p->control < FS_FW_CTRL_SETPOINT || p->control > FS_FW_CTRL_TORQUE)
        FAIL("control must be setpoint, joystick, hydraulic or torque");
    p->nb = p->compliant ? 3 : 0;
    p->n = p->nb + p->n_arm;

    /* Every numeric entry must be finite and in range (direct struct edits
     * bypass fs_fw_params_set). */
    for (int i = 0; i < N_ENTRIES; i++) {
        const char *base = (const char *)p + entries[i].offset;
        for (int k = 0; k < entries[i].count; k++) {
            double v = entries[i].is_int ? ((const int *)base)[k] : ((const double *)base)[k];
            if (!isfinite(v) || v < entries[i].lo || v > entries[i].hi)
                FAIL("parameter \"%s\" = %g is outside [%g, %g]", entries[i].name, v, entries[i].lo,
                     entries[i].hi);
        }
    }
    if (p->xs_min >= p->xs_max || p->xb_min >= p->xb_max || p->q1_min >= p->q1_max)
        FAIL("cylinder or swing limits: min must be below max");
    if (p->xs_min <= fabs(p->l1s - p->l2s) || p->xs_max >= p->l1s + p->l2s)
        FAIL("stick cylinder range does not fit its triangle (l1s, l2s)");
    if (p->xb_min <= fabs(p->l1b - p->l2b) || p->xb_max >= p->l1b + p->l2b)
        FAIL("boom cylinder range does not fit its triangle (l1b, l2b)");
    if (p->rod_b >= p->bore_b || p->rod_s >= p->bore_s)
        FAIL("a cylinder rod must be thinner than its bore");
    if (p->p_tank >= p->p_supply)
        FAIL("p_tank must be below p_supply");
    if (fs_fw_terrain_finalize(&p->terrain, err, errlen) != 0)
        return -1;
    /* Wheels (fw_contact.h): the single-tire values and the spacings that
     * give back k_roll = k l_roll², k_pitch = k l_pitch² (Eq. 4.4–4.9). */
    p->wheel_k = p->k_z / 4.0, p->wheel_b = p->b_z / 4.0;
    {
        const double hx = sqrt(p->k_pitch / p->k_z), hy = sqrt(p->k_roll / p->k_z);
        const double sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
        for (int i = 0; i < 4; i++)
            p->wheel_xy[i][0] = sx[i] * hx, p->wheel_xy[i][1] = sy[i] * hy;
    }
    p->bogie_warp_max = fs_fw_bogie_warp_max(p);
    fs_fw_hyd_derive(p);
    {
        double h, gx, gy;
        fs_fw_terrain_height(&p->terrain, 0.0, 0.0, &h, &gx, &gy);
        const double nz = 1.0 / sqrt(1.0 + gx * gx + gy * gy);
        if (p->compliant) {
            p->ground_depth = p->wheel_depth;
        } else {
            /* Fixed base: frame 0 sits p01_z − d1 above the base COM (the
             * swing frame is at p01 on a compliant base, d1 above frame 0 on
             * a fixed one). Off level ground the base lies on the ground:
             * its tilt is the ground normal's, wR0 e_z = n (Eq. 3.54). */
            p->ground_depth = (p->wheel_depth + p->p01[2] - p->d1) / nz;
            if (p->terrain.kind != FS_FW_GROUND_LEVEL) {
                p->tilt_roll = asin(gy * nz);
                p->tilt_pitch = atan(-gx);
            }
        }
    }
    fs_fw_joint_limits(p, p->q_lo, p->q_hi);
    p->cyl_cs[0][0] = cos(p->delta + p->psi_b), p->cyl_cs[0][1] = sin(p->delta + p->psi_b);
    p->cyl_cs[1][0] = cos(M_PI + p->psi_s), p->cyl_cs[1][1] = sin(M_PI + p->psi_s);
    if (p->q0_pin_hanging) {
        /* Eq. 6.24 / 6.25: the pin hangs plumb; on a fixed tilted base the
         * tilt pitch plays the role of the initial base pitch. */
        p->q0[3] = -(M_PI / 2.0 + p->q0[1] + p->q0[2] - (p->compliant ? 0.0 : p->tilt_pitch));
        p->q0[4] = 0.0;
    }
    p->mech_load = fs_fw_carried_load(p, p->tree_mass);
    fs_fw_mech_build(p, p->mech_load, &p->mech);
    p->finalized = 1;
    return 0;
#undef FAIL
}
