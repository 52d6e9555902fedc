/* shovel_params.c — defaults, named overrides and finalize for the shovel. */
#include "shovel_params.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "shovel_arm.h"
#include "shovel_body.h"
#include "shovel_ctrl.h"
#include "shovel_motor.h"
#include "shovel_signal.h"

#define DEG (M_PI / 180.0)

void fs_sh_prism_inertia(double m, double a, double b, double c, double I[3])
{
    I[0] = m * (b * b + c * c) / 12.0;
    I[1] = m * (a * a + c * c) / 12.0;
    I[2] = m * (a * a + b * b) / 12.0;
}

void fs_sh_handle_dipper_inertia(int thesis, double I[3])
{
    /* Handle: 8.96 m along z (the thesis's figure for 354.25 in), 1.037 m
     * along x, 0.4 m along y (5.92)–(5.94). Dipper: 2.96 m along x, 3.72 m
     * along y and z (5.98)–(5.100). Offsets D1 = 0.5 m, D2 = 0.3 m (?) along
     * the handle (5.101)–(5.102). */
    double h[3], d[3], m4 = 19976.0, m5 = 39498.0, D1 = 0.5, D2 = 0.3;
    fs_sh_prism_inertia(m4, 1.037, 0.4, 8.96, h);
    fs_sh_prism_inertia(m5, 2.96, 3.72, 3.72, d);
    double sgn = thesis ? -1.0 : 1.0;
    I[0] = h[0] + sgn * m4 * D1 * D1 + d[0] + sgn * m5 * D2 * D2;
    I[1] = h[1] + sgn * m4 * D1 * D1 + d[1] + sgn * m5 * D2 * D2;
    I[2] = h[2] + d[2];
}

void fs_shovel_params_variant(fs_shovel_params *p, int thesis)
{
    p->transmission = thesis ? FS_SH_GEAR_ONLY : FS_SH_ROPE;
    p->coupling = thesis ? FS_SH_EXPLICIT : FS_SH_IMPLICIT;
    p->handle_cm = thesis ? FS_SH_CM_MOVING : FS_SH_CM_FIXED;
    p->impact = thesis ? FS_SH_IMPACT_ADD : FS_SH_IMPACT_OPPOSE;
    p->thesis_inertia = thesis;
    p->thesis_boom_cm = thesis;
    p->thesis_dig_angle = thesis;
    p->thesis_friction = thesis;
    p->payload_as_force = thesis;
    p->variant_thesis = thesis;
    p->thesis_td_gain = thesis && p->motor_set == FS_SH_MOTORS_EMPIRICAL;
    p->thesis_gains = thesis && p->motor_set != FS_SH_MOTORS_CONSISTENT;
}

void fs_shovel_params_default(fs_shovel_params *p)
{
    memset(p, 0, sizeof *p);
    /* thesis Sec. 5.3, thesis Eq. 2.7–2.29, docs/models.md S2 */
    p->L1 = 3.3528, p->L2 = 6.096, p->L3 = 0.254, p->L4 = 8.998, p->boom_len = 15.24;
    p->x0 = 9.0, p->y0 = 0.0, p->z0 = -1.5;
    /* thesis Sec. 5.3, docs/models.md S3 */
    p->m1 = 154814, p->m2 = 61290, p->m3 = 45.4, p->m4 = 19976, p->m5 = 39498;
    /* docs/models.md S3: gantry Izz (5.71); its Ixx, Iyy never enter (ω1 ∥ z1) — 0.6 Izz
     * [P] keeps the tensor physical for URDF export. Boom [D], saddle as the
     * thesis's reference set. I4 is set by finalize from thesis_inertia. */
    p->I1[0] = p->I1[1] = 0.6 * 1082021.0, p->I1[2] = 1082021.0;
    p->I2[0] = 10215, p->I2[1] = p->I2[2] = 1191363;
    p->I3[0] = 27.33, p->I3[1] = 21.75, p->I3[2] = 21.75;
    p->g = 9.8;
    /* docs/models.md S4 [P] */
    p->R_h = 0.711, p->R_c = 0.5207;
    /* docs/models.md S2 [P] limits; end stops [P]: stiff enough to hold the machine,
     * soft enough for a 1 ms step with the reflected motor inertia. */
    p->th3_min = -60 * DEG, p->th3_max = 60 * DEG, p->d4_min = 1.0, p->d4_max = 8.5;
    p->k_stop_th3 = 5e8, p->c_stop_th3 = 2e7, p->k_stop_d4 = 5e7, p->c_stop_d4 = 2e6;
    p->motor_set = FS_SH_MOTORS_CONSISTENT;
    fs_shovel_params_variant(p, 0);
    p->accel_filter_tau = 0.05; /* docs/models.md S4 [P] */
    p->anchored_trig = 1;       /* docs/models.md S9 */
    /* (9.19) ITAE prototype, ω0 ≈ 50 rad/s */
    p->pole_p2 = 87.5, p->pole_p1 = 5374.5, p->pole_p0 = 124969.0;
    p->deadband = 0.05,
    p->ref_rate = 2.0;  /* docs/models.md S10 [P]: 5 % dead band, full scale in 0.5 s */
    p->filter_hz = 5.0; /* thesis Sec. 9.3–9.4, docs/models.md S5 [P] */
    /* thesis Ch. 8, docs/models.md S8 [P] */
    p->structural = 0;
    p->mode_hz = 33.0, p->mode_zeta = 0.03;
    p->noise = 0;
    p->noise_v = 2.0, p->noise_i = 10.0;       /* [P] */
    p->spike_rate = 0.05, p->spike_amp = 30.0; /* one per 20 s [P]; 60 V / 300 A */
    p->seed = 1;
    /* thesis Sec. 6.3, Eq. 6.34, docs/models.md S3, thesis Ch. 6, Eq. 6.1–6.46, docs/models.md S6
     */
    fs_sh_soil *s = &p->soil;
    s->Mp = 10000, s->Mb = 39498, s->Hf = 1.0, s->phi = 20 * DEG, s->mu = 0.58;
    s->gamma = 15500, s->kp = 4.5, s->kr = 4.5, s->n_teeth = 6, s->wT = 0.42, s->wL = 0.35;
    s->D = 5.0; /* [P] */
    s->FI = 9800, s->FII = 4900;
    s->beta = 38 * DEG, s->Hb = 8.0,
    s->v_smooth =
        0.01; /* docs/models.md S6, thesis Eq. 6.29–6.33, 6.43–6.46, docs/models.md S6 [P] */
    s->hard_factor = 1.3; /* [P] */
    s->rate_easy = 0.1,
    s->rate_hard = 0.5; /* thesis Sec. 6.2, Eq. 6.9–6.17, docs/models.md S6 [P] */
    s->E_star = 2.79e10, s->R_frag = 0.5, s->M_frag = 1000;
    s->dump_time = 1.0; /* [P] */
    /* [P] pit floor at the toe level in front of the face: a penalty contact
     * stiff enough to carry the dipper (≈ 3 cm under its weight), damped
     * against the reflected drive inertias, soft enough for a 1 ms step. */
    s->floor_k = 2e7, s->floor_c = 2e6;
    /* [P] soil heterogeneity: calibrated so the simulated HDI falls in the
     * thesis's simulated ranges (easy 0.2–0.4, hard 0.5–0.9, thesis Sec. 9.9, Eq. 9.75–9.76,
     * docs/models.md S9/S4); hard digging is slower (longer correlation: more low-frequency
     * content, Ch. 8) */
    s->noise_easy = 0.02, s->noise_hard = 0.065, s->noise_tau = 0.02, s->noise_tau_hard = 0.1;
    fs_sh_motor_load_set(p->motor, p->motor_set);
}

/* ---- named parameters ---- */

typedef enum { K_DOUBLE, K_FLAG, K_ENUM, K_MOTOR, K_SOIL, K_U32 } key_kind;

typedef struct {
    const char *key;
    key_kind kind;
    size_t off;               /* into params, fs_sh_motor or fs_sh_soil */
    const char *const *names; /* K_ENUM */
} key_def;

static const char *const N_MOTORS[] = {"consistent", "analytical", "empirical", NULL};
static const char *const N_TRANS[] = {"rope", "gear", NULL};
static const char *const N_COUP[] = {"implicit", "explicit", NULL};
static const char *const N_CM[] = {"fixed", "moving", NULL};
static const char *const N_IMPACT[] = {"oppose", "add", "hertz", "off", NULL};
static const char *const N_INTEG[] = {"held", "full", NULL};
static const char *const N_BODY[] = {"closed", "chain", NULL};

#define P_(f) offsetof(fs_shovel_params, f)
#define M_(f) offsetof(fs_sh_motor, f)
#define S_(f) offsetof(fs_sh_soil, f)
static const key_def KEYS[] = {
    {"L1", K_DOUBLE, P_(L1), 0},
    {"L2", K_DOUBLE, P_(L2), 0},
    {"L3", K_DOUBLE, P_(L3), 0},
    {"L4", K_DOUBLE, P_(L4), 0},
    {"boom_len", K_DOUBLE, P_(boom_len), 0},
    {"x0", K_DOUBLE, P_(x0), 0},
    {"y0", K_DOUBLE, P_(y0), 0},
    {"z0", K_DOUBLE, P_(z0), 0},
    {"m1", K_DOUBLE, P_(m1), 0},
    {"m2", K_DOUBLE, P_(m2), 0},
    {"m3", K_DOUBLE, P_(m3), 0},
    {"m4", K_DOUBLE, P_(m4), 0},
    {"m5", K_DOUBLE, P_(m5), 0},
    {"g", K_DOUBLE, P_(g), 0},
    {"c4_fixed", K_DOUBLE, P_(c4_fixed), 0},
    {"R_h", K_DOUBLE, P_(R_h), 0},
    {"R_c", K_DOUBLE, P_(R_c), 0},
    {"th3_min", K_DOUBLE, P_(th3_min), 0},
    {"th3_max", K_DOUBLE, P_(th3_max), 0},
    {"d4_min", K_DOUBLE, P_(d4_min), 0},
    {"d4_max", K_DOUBLE, P_(d4_max), 0},
    {"k_stop_th3", K_DOUBLE, P_(k_stop_th3), 0},
    {"k_stop_d4", K_DOUBLE, P_(k_stop_d4), 0},
    {"c_stop_th3", K_DOUBLE, P_(c_stop_th3), 0},
    {"c_stop_d4", K_DOUBLE, P_(c_stop_d4), 0},
    {"motor_set", K_ENUM, P_(motor_set), N_MOTORS},
    {"transmission", K_ENUM, P_(transmission), N_TRANS},
    {"coupling", K_ENUM, P_(coupling), N_COUP},
    {"handle_cm", K_ENUM, P_(handle_cm), N_CM},
    {"impact", K_ENUM, P_(impact), N_IMPACT},
    {"integrator", K_ENUM, P_(integrator), N_INTEG},
    {"body", K_ENUM, P_(body), N_BODY},
    {"reference_step", K_FLAG, P_(reference_step), 0},
    {"anchored_trig", K_FLAG, P_(anchored_trig), 0},
    {"thesis_inertia", K_FLAG, P_(thesis_inertia), 0},
    {"thesis_boom_cm", K_FLAG, P_(thesis_boom_cm), 0},
    {"thesis_dig_angle", K_FLAG, P_(thesis_dig_angle), 0},
    {"thesis_friction", K_FLAG, P_(thesis_friction), 0},
    {"payload_as_force", K_FLAG, P_(payload_as_force), 0},
    {"thesis_td_gain", K_FLAG, P_(thesis_td_gain), 0},
    {"thesis_gains", K_FLAG, P_(thesis_gains), 0},
    {"accel_filter_tau", K_DOUBLE, P_(accel_filter_tau), 0},
    {"pole_p2", K_DOUBLE, P_(pole_p2), 0},
    {"pole_p1", K_DOUBLE, P_(pole_p1), 0},
    {"pole_p0", K_DOUBLE, P_(pole_p0), 0},
    {"deadband", K_DOUBLE, P_(deadband), 0},
    {"ref_rate", K_DOUBLE, P_(ref_rate), 0},
    {"filter_hz", K_DOUBLE, P_(filter_hz), 0},
    {"structural", K_FLAG, P_(structural), 0},
    {"mode_zeta", K_DOUBLE, P_(mode_zeta), 0},
    {"mode_hz", K_DOUBLE, P_(mode_hz), 0},
    {"noise", K_FLAG, P_(noise), 0},
    {"noise_v", K_DOUBLE, P_(noise_v), 0},
    {"noise_i", K_DOUBLE, P_(noise_i), 0},
    {"spike_rate", K_DOUBLE, P_(spike_rate), 0},
    {"spike_amp", K_DOUBLE, P_(spike_amp), 0},
    {"seed", K_U32, P_(seed), 0},
    {"Ra", K_MOTOR, M_(Ra), 0},
    {"La", K_MOTOR, M_(La), 0},
    {"kt", K_MOTOR, M_(kt), 0},
    {"k2", K_MOTOR, M_(k2), 0},
    {"J", K_MOTOR, M_(J), 0},
    {"Ia", K_MOTOR, M_(Ia), 0},
    {"b", K_MOTOR, M_(b), 0},
    {"v_max", K_MOTOR, M_(v_max), 0},
    {"i_max", K_MOTOR, M_(i_max), 0},
    {"w_rated", K_MOTOR, M_(w_rated), 0},
    {"r", K_MOTOR, M_(r), 0},
    {"Mp", K_SOIL, S_(Mp), 0},
    {"Mb", K_SOIL, S_(Mb), 0},
    {"Hf", K_SOIL, S_(Hf), 0},
    {"phi", K_SOIL, S_(phi), 0},
    {"mu", K_SOIL, S_(mu), 0},
    {"gamma", K_SOIL, S_(gamma), 0},
    {"kp", K_SOIL, S_(kp), 0},
    {"kr", K_SOIL, S_(kr), 0},
    {"n_teeth", K_SOIL, S_(n_teeth), 0},
    {"wT", K_SOIL, S_(wT), 0},
    {"wL", K_SOIL, S_(wL), 0},
    {"D", K_SOIL, S_(D), 0},
    {"FI", K_SOIL, S_(FI), 0},
    {"FII", K_SOIL, S_(FII), 0},
    {"beta", K_SOIL, S_(beta), 0},
    {"Hb", K_SOIL, S_(Hb), 0},
    {"v_smooth", K_SOIL, S_(v_smooth), 0},
    {"hard_factor", K_SOIL, S_(hard_factor), 0},
    {"rate_easy", K_SOIL, S_(rate_easy), 0},
    {"rate_hard", K_SOIL, S_(rate_hard), 0},
    {"E_star", K_SOIL, S_(E_star), 0},
    {"R_frag", K_SOIL, S_(R_frag), 0},
    {"M_frag", K_SOIL, S_(M_frag), 0},
    {"dump_time", K_SOIL, S_(dump_time), 0},
    {"noise_easy", K_SOIL, S_(noise_easy), 0},
    {"noise_hard", K_SOIL, S_(noise_hard), 0},
    {"noise_tau", K_SOIL, S_(noise_tau), 0},
    {"noise_tau_hard", K_SOIL, S_(noise_tau_hard), 0},
    {"floor_k", K_SOIL, S_(floor_k), 0},
    {"floor_c", K_SOIL, S_(floor_c), 0},
};
#define N_KEYS (sizeof KEYS / sizeof KEYS[0])

const char *const fs_shovel_param_keys[] = {
    "variant (thesis|recommended)",
    "<key> for geometry/options: L1 L2 L3 L4 boom_len x0 y0 z0 "
    "m1..m5 g c4_fixed R_h R_c th3_min th3_max d4_min d4_max k_stop_* c_stop_* motor_set "
    "transmission coupling handle_cm impact integrator body reference_step anchored_trig "
    "thesis_* "
    "payload_as_force "
    "accel_filter_tau "
    "pole_p* "
    "deadband ref_rate filter_hz structural mode_hz mode_zeta noise noise_v noise_i "
    "spike_rate spike_amp seed",
    "<swing|hoist|crowd>.<Ra La kt k2 J Ia b v_max i_max w_rated r>",
    "soil.<Mp Mb Hf phi mu gamma kp kr n_teeth wT wL D FI FII beta Hb v_smooth hard_factor "
    "rate_easy rate_hard E_star R_frag M_frag dump_time noise_easy noise_hard noise_tau "
    "noise_tau_hard>",
    NULL};

int fs_shovel_params_set(fs_shovel_params *p, const char *key, double number, const char *text,
                         char *err, size_t errlen)
{
    if (!strcmp(key, "variant")) {
        if (text && (!strcmp(text, "thesis") || !strcmp(text, "recommended"))) {
            fs_shovel_params_variant(p, !strcmp(text, "thesis"));
            return 0;
        }
        snprintf(err, errlen, "variant must be \"thesis\" or \"recommended\"");
        return -1;
    }
    const char *name = key;
    int motor = -1, soil = 0;
    static const char *const mnames[3] = {"swing.", "hoist.", "crowd."};
    for (int j = 0; j < 3; j++)
        if (!strncmp(key, mnames[j], 6))
            motor = j, name = key + 6;
    if (!strncmp(key, "soil.", 5))
        soil = 1, name = key + 5;
    for (size_t k = 0; k < N_KEYS; k++) {
        const key_def *d = &KEYS[k];
        if (strcmp(d->key, name))
            continue;
        if ((d->kind == K_MOTOR) != (motor >= 0) || (d->kind == K_SOIL) != soil)
            continue;
        if (d->kind == K_ENUM) {
            if (!text) {
                snprintf(err, errlen, "%s takes a name", key);
                return -1;
            }
            for (int v = 0; d->names[v]; v++)
                if (!strcmp(d->names[v], text)) {
                    *(int *)((char *)p + d->off) = v;
                    /* Choosing a motor set loads its constants; later keys
                     * may override single values. */
                    if (d->off == P_(motor_set)) {
                        fs_sh_motor_load_set(p->motor, p->motor_set);
                        /* the thesis variant's motor-dependent choices follow */
                        p->thesis_td_gain =
                            p->variant_thesis && p->motor_set == FS_SH_MOTORS_EMPIRICAL;
                        p->thesis_gains =
                            p->variant_thesis && p->motor_set != FS_SH_MOTORS_CONSISTENT;
                    }
                    return 0;
                }
            snprintf(err, errlen, "%s: unknown value \"%s\"", key, text);
            return -1;
        }
        if (text) {
            snprintf(err, errlen, "%s takes a number", key);
            return -1;
        }
        if (!isfinite(number)) {
            snprintf(err, errlen, "%s must be finite", key);
            return -1;
        }
        char *base = (char *)p;
        if (d->kind == K_MOTOR)
            base = (char *)&p->motor[motor];
        else if (d->kind == K_SOIL)
            base = (char *)&p->soil;
        if (d->kind == K_FLAG) {
            if (number != 0.0 && number != 1.0) {
                snprintf(err, errlen, "%s must be 0 or 1", key);
                return -1;
            }
            *(int *)(base + d->off) = (int)number;
        } else if (d->kind == K_U32) {
            if (number < 0 || number > 4294967295.0 || number != floor(number)) {
                snprintf(err, errlen, "%s must be an integer in [0, 2^32)", key);
                return -1;
            }
            *(uint32_t *)(base + d->off) = (uint32_t)number;
        } else {
            *(double *)(base + d->off) = number;
        }
        return 0;
    }
    snprintf(err, errlen, "unknown shovel parameter \"%s\"", key);
    return -1;
}

/* ---- finalize ---- */

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            snprintf(err, errlen, __VA_ARGS__);                                                    \
            return -1;                                                                             \
        }                                                                                          \
    } while (0)

int fs_shovel_params_finalize(fs_shovel_params *p, char *err, size_t errlen)
{
    CHECK(p->L1 > 0 && p->L2 > 0 && p->L3 >= 0 && p->L4 > 0, "L1, L2, L4 must be > 0, L3 >= 0");
    CHECK(p->boom_len > p->L2, "boom_len must exceed L2");
    CHECK(p->m1 > 0 && p->m2 > 0 && p->m3 >= 0 && p->m4 > 0 && p->m5 > 0,
          "masses must be positive");
    CHECK(p->g >= 0 && p->g < 20, "g must be in [0, 20) m/s^2");
    CHECK(p->R_h > 0 && p->R_c > 0, "R_h and R_c must be > 0");
    CHECK(p->th3_min < p->th3_max && p->th3_min > -M_PI / 2 && p->th3_max < M_PI / 2,
          "th3 limits must satisfy -pi/2 < th3_min < th3_max < pi/2");
    CHECK(p->d4_min > 0 && p->d4_min < p->d4_max, "d4 limits must satisfy 0 < d4_min < d4_max");
    CHECK(p->k_stop_th3 >= 0 && p->k_stop_d4 >= 0 && p->c_stop_th3 >= 0 && p->c_stop_d4 >= 0,
          "end-stop stiffness and damping must be >= 0");
    CHECK(p->motor_set <= FS_SH_MOTORS_EMPIRICAL, "motor_set out of range");
    CHECK(p->transmission <= FS_SH_GEAR_ONLY && p->coupling <= FS_SH_EXPLICIT &&
              p->handle_cm <= FS_SH_CM_MOVING && p->impact <= FS_SH_IMPACT_OFF &&
              p->integrator <= FS_SH_INTEGRATOR_FULL && p->body <= FS_SH_BODY_CHAIN,
          "option out of range");
    CHECK(p->accel_filter_tau > 0, "accel_filter_tau must be > 0");
    CHECK(p->pole_p2 > 0 && p->pole_p1 > 0 && p->pole_p0 > 0 &&
              p->pole_p2 * p->pole_p1 > p->pole_p0,
          "pole_p2, pole_p1, pole_p0 must give a stable (Hurwitz) cubic");
    CHECK(p->deadband >= 0 && p->deadband < 1, "deadband must be in [0, 1)");
    CHECK(p->ref_rate > 0, "ref_rate must be > 0");
    CHECK(p->filter_hz > 0 && p->filter_hz < 200, "filter_hz must be in (0, 200)");
    CHECK(p->mode_zeta > 0 && p->mode_zeta < 1, "mode_zeta must be in (0, 1)");
    CHECK(p->mode_hz > 0 && p->mode_hz < 200, "mode_hz must be in (0, 200)");
    CHECK(p->noise_v >= 0 && p->noise_i >= 0 && p->spike_rate >= 0 && p->spike_amp >= 0,
          "noise levels must be >= 0");
    CHECK(!p->thesis_gains || p->motor_set != FS_SH_MOTORS_CONSISTENT,
          "thesis_gains needs motor_set analytical or empirical (set C has no printed gains)");
    const fs_sh_soil *s = &p->soil;
    CHECK(s->Mp >= 0 && s->Mb > 0 && s->Hf >= 0 && s->mu >= 0 && s->gamma >= 0 && s->kp >= 0 &&
              s->kr >= 0 && s->n_teeth >= 0 && s->wT >= 0 && s->wL >= 0,
          "soil constants must be >= 0 (Mb > 0)");
    CHECK(s->D > 0, "soil.D must be > 0");
    CHECK(s->phi > -M_PI / 2 && s->phi < M_PI / 2, "soil.phi must be in (-pi/2, pi/2)");
    CHECK(s->beta > 0 && s->beta < M_PI / 2 && s->Hb > 0, "soil.beta in (0, pi/2), soil.Hb > 0");
    CHECK(s->v_smooth > 0 && s->hard_factor > 0, "soil.v_smooth and soil.hard_factor > 0");
    CHECK(s->floor_k >= 0 && s->floor_c >= 0, "soil.floor_k and soil.floor_c must be >= 0");
    CHECK(s->rate_easy >= 0 && s->rate_hard >= 0 && s->E_star > 0 && s->R_frag > 0 && s->M_frag > 0,
          "impact constants must be positive");
    CHECK(s->dump_time >= 0 && s->noise_easy >= 0 && s->noise_hard >= 0 && s->noise_tau > 0 &&
              s->noise_tau_hard > 0,
          "soil.dump_time, noise levels >= 0, soil.noise_tau and noise_tau_hard > 0");
    static const char *const mname[3] = {"swing", "hoist", "crowd"};
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        CHECK(m->Ra > 0 && m->La > 0 && m->J > 0 && m->Ia > 0, "%s: Ra, La, J, Ia must be > 0",
              mname[j]);
        CHECK(m->kt >= 0 && m->k2 >= 0 && m->b >= 0, "%s: kt, k2, b must be >= 0", mname[j]);
        CHECK(m->v_max > 0 && m->i_max > 0 && m->w_rated > 0 && m->r > 0,
              "%s: v_max, i_max, w_rated, r must be > 0", mname[j]);
    }

    /* Options that change numbers. */
    fs_sh_handle_dipper_inertia(p->thesis_inertia, p->I4);
    p->boom_cm = p->thesis_boom_cm ? p->L2 / 2.0 : p->boom_len / 2.0;
    if (!(p->c4_fixed > 0))
        p->c4_fixed = p->m4 * (p->L4 / 2.0) /
                      (p->m4 + p->m5); /* thesis Ch. 4, docs/models.md S4 [P] ≈ 1.51 m */
    CHECK(fs_sh_build_chain(p) == 0, "the shovel chain is malformed (non-finite parameter?)");
    /* The closed form needs the chain's planar structure; every parameter set keeps it, and a
     * chain without it would fall back to the generic path (arm.valid = 0). */
    (void)fs_sh_arm_build(p);
    const double k = 0.70710678118654752440;
    p->sheave[0] = p->L1 + p->boom_len * k;
    p->sheave[1] = p->boom_len * k;
    int rope = p->transmission == FS_SH_ROPE;
    p->gx[0] = p->motor[0].r;
    p->gx[1] = rope ? -p->R_h * p->motor[1].r : p->motor[1].r;
    p->gx[2] = rope ? p->R_c * p->motor[2].r : p->motor[2].r;

    for (int j = 0; j < 3; j++) {
        fs_sh_motor *m = &p->motor[j];
        fs_sh_motor_derive(m, p->thesis_td_gain);
        double coef[5];
        fs_sh_motor_coef(m, coef);
        double gk[5];
        if (p->thesis_gains && fs_sh_thesis_gains(p->motor_set, j, gk) == 0) {
            m->k_w = gk[0], m->k_i = gk[1], m->k_I = gk[2], m->c_w = gk[3], m->c_d = gk[4];
        } else {
            CHECK(m->kt > 0, "%s: kt must be > 0 for pole placement", mname[j]);
            fs_sh_place_poles(coef, p->pole_p2, p->pole_p1, p->pole_p0, &m->k_w, &m->k_i, &m->k_I);
            fs_sh_feedforward(coef, m->d, &m->c_w, &m->c_d);
        }
    }
    p->dt_design = 1e-3;
    p->soil.tan_beta = tan(p->soil.beta);
    p->soil.tan_beta_beta = p->soil.beta;
    p->soil_decay[0] = exp(-p->dt_design / p->soil.noise_tau);
    p->soil_decay[1] = exp(-p->dt_design / p->soil.noise_tau_hard);
    fs_sh_butter2(p->filter_hz, p->dt_design, p->bw_b, p->bw_a);
    fs_sh_mode_zoh(p->mode_hz, p->mode_zeta, p->dt_design, p->mode_phi, p->mode_gam);
    p->finalized = 1;
    return 0;
}
