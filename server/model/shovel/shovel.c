/* shovel.c — the shovel's fs_model descriptor, observe() and field tables. */
#include "shovel.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "core/linalg.h"
#include "shovel_frames.h"
#include "shovel_kin.h"
#include "shovel_params.h"
#include "shovel_step.h"
#include "shovel_trans.h"

/* An instance's state must stay small (under 2 KiB, so 1000 instances fit in cache-friendly
 * memory). */
_Static_assert(sizeof(fs_shovel_state) < 2048, "fs_shovel_state must stay under 2 KiB");

void fs_shovel_observe(const fs_shovel_params *p, const fs_shovel_state *s, fs_shovel_obs *o)
{
    memset(o, 0, sizeof *o);
    o->t = s->t;
    for (int j = 0; j < 3; j++) {
        o->q[j] = s->q[j];
        o->qd[j] = s->qd[j];
        o->wm[j] = s->wm[j];
        o->ia[j] = s->ia[j];
        o->v[j] = s->v[j];
        o->ia_rep[j] = s->i_rep[j];
        o->v_rep[j] = s->v_rep[j];
        o->torque[j] = p->motor[j].kt * s->ia[j];
        o->tload[j] = s->tload[j];
        o->tau[j] = s->tau[j];
        o->wref[j] = s->wref[j];
    }
    fs_sh_motor_angles(p, s->q, o->motor_angle);
    o->rope_length = fs_sh_rope_length(p, s->q[1], s->q[2], NULL, NULL);
    fs_sh_fk(p, s->q, o->bucket0);
    fs_sh_to_site(p, o->bucket0, o->bucket6);
    double j[9], v0[3];
    fs_sh_jacobian(p, s->q, j);
    fs_m3_mulv(v0, j, s->qd);
    fs_sh_vec_to_site(v0, o->bucket_v6);
    o->cut_angle = s->q[1] + M_PI / 4.0;
    /* Drawing points in {0}: boom foot {2}, shipper shaft {3}, handle axis {4},
     * boom-point sheave, all in the current swing plane. */
    double c1 = cos(s->q[0]), s1 = sin(s->q[0]), k = 0.70710678118654752440;
    double rho3 = p->L1 + k * p->L2, z3 = k * p->L2;
    double psi = s->q[1] - M_PI / 4.0;
    double rho4 = rho3 - p->L3 * sin(psi), z4 = z3 + p->L3 * cos(psi);
    fs_v3_set(o->boom_foot0, c1 * p->L1, s1 * p->L1, 0.0);
    fs_v3_set(o->saddle0, c1 * rho3, s1 * rho3, z3);
    fs_v3_set(o->handle_axis0, c1 * rho4, s1 * rho4, z4);
    fs_v3_set(o->sheave0, c1 * p->sheave[0], s1 * p->sheave[0], p->sheave[1]);
    o->F5[0] = s->F5[0];
    o->F5[1] = s->F5[1];
    for (int i = 0; i < 8; i++)
        o->dig_forces[i] = s->forces[i];
    o->payload = s->payload;
    o->lambda = s->lambda;
    o->phase = s->phase;
    o->in_pile = s->in_pile;
    o->digging = s->digging;
    o->ap_phase = s->ap_phase;
    o->hdi = s->hdi, o->cdi = s->cdi, o->hvdi = s->hvdi, o->hcdi = s->hcdi;
    o->cvdi = s->cvdi, o->ccdi = s->ccdi;
    o->n_digs = s->n_digs;
    double toe6[3] = {0, 0, 0};
    fs_sh_from_site(p, toe6, o->pile_origin0);
    o->pile_beta = p->soil.beta;
    o->pile_height = p->soil.Hb;
    o->L1 = p->L1, o->L2 = p->L2, o->L3 = p->L3, o->boom_len = p->boom_len;
    o->d4_max = p->d4_max;
    o->payload_max = p->soil.Mp;
}

/* ---- fs_model glue ---- */

static void m_params_default(void *p)
{
    fs_shovel_params_default(p);
}
static int m_params_set(void *p, const char *key, double number, const char *text, char *err,
                        size_t errlen)
{
    return fs_shovel_params_set(p, key, number, text, err, errlen);
}
static int m_params_finalize(void *p, char *err, size_t errlen)
{
    return fs_shovel_params_finalize(p, err, errlen);
}
static void m_state_init(const void *p, void *s)
{
    fs_shovel_state_init(p, s);
}
static void m_command_neutral(const void *p, void *c)
{
    fs_shovel_command_neutral(p, c);
}
static void m_hold(const void *p, const void *s, const void *last, void *c)
{
    fs_shovel_hold(p, s, last, c);
}
static void m_step(const void *p, void *s, const void *c, double dt)
{
    fs_shovel_step(p, s, c, dt);
}
static void m_observe(const void *p, const void *s, void *o)
{
    fs_shovel_observe(p, s, o);
}
static unsigned m_link_frames(const void *p, const void *o, fs_link_frame *out)
{
    return fs_sh_link_frames(p, o, out);
}
static void m_fault(const void *p, void *s, const fs_fault *f)
{
    (void)p;
    fs_sh_faults_apply(&((fs_shovel_state *)s)->faults, f);
}

#define CF(name, type, field, count, unit, doc)                                                    \
    {                                                                                              \
        name, type, offsetof(fs_shovel_command, field), count, unit, doc                           \
    }
static const fs_field CMD_FIELDS[] = {
    CF("axis", FS_FIELD_F64, axis, 3, "1",
       "joysticks swing, hoist, crowd in [-1, 1] (+ = swing left, hoist up, crowd out); 5 % "
       "dead band, full scale in 0.5 s"),
    CF("direct", FS_FIELD_F64, direct, 3, "rad/s|V",
       "mode 1: motor speed references [rad/s]; mode 2: armature voltages [V]"),
    CF("mode", FS_FIELD_U32, mode, 1, "", "0 joystick, 1 speed refs, 2 voltages, 3 autopilot"),
    CF("trip", FS_FIELD_U32, trip, 1, "", "dipper-trip counter: each new value dumps once"),
    CF("digging", FS_FIELD_U32, digging, 1, "", "digging condition: 0 easy, 1 hard"),
};

#define OF(name, field, count, unit, doc)                                                          \
    {                                                                                              \
        name, FS_FIELD_F64, offsetof(fs_shovel_obs, field), count, unit, doc                       \
    }
static const fs_field OBS_FIELDS[] = {
    OF("t", t, 1, "s", "simulated time"),
    OF("q", q, 3, "rad|rad|m", "joints: swing θ1, saddle θ3, crowd extension d4"),
    OF("qd", qd, 3, "rad/s|rad/s|m/s", "joint rates"),
    OF("motor_angle", motor_angle, 3, "rad", "motor shaft angles swing, hoist, crowd"),
    OF("motor_speed", wm, 3, "rad/s", "motor speeds swing, hoist, crowd"),
    OF("current", ia, 3, "A", "armature currents (raw)"),
    OF("voltage", v, 3, "V", "armature voltages applied (raw)"),
    OF("current_reported", ia_rep, 3, "A", "armature currents, 5 Hz low-pass + noise"),
    OF("voltage_reported", v_rep, 3, "V", "armature voltages, 5 Hz low-pass + noise"),
    OF("motor_torque", torque, 3, "N m", "electromagnetic torque kt·ia"),
    OF("load_torque", tload, 3, "N m", "motor-side load torque (gravity, coupling, digging)"),
    OF("joint_load", tau, 3, "N m|N m|N", "joint generalized forces τ1, τ3, f4"),
    OF("speed_ref", wref, 3, "rad/s", "motor speed references after rate limit"),
    OF("rope_length", rope_length, 1, "m", "hoist rope span, boom-point sheave to bucket"),
    OF("bucket", bucket0, 3, "m", "bucket frame {5} origin in the base frame {0} (z up)"),
    OF("bucket_site", bucket6, 3, "m", "bucket in the work-site frame {6} (x to face, y down)"),
    OF("bucket_velocity_site", bucket_v6, 3, "m/s", "bucket velocity in {6}"),
    OF("cut_angle", cut_angle, 1, "rad", "elevation of the cutting direction x5 (θ3 + 45°)"),
    OF("boom_foot", boom_foot0, 3, "m", "boom-foot pin in {0}"),
    OF("saddle", saddle0, 3, "m", "shipper shaft (saddle pivot) in {0}"),
    OF("handle_axis", handle_axis0, 3, "m", "handle axis at the saddle (frame {4}) in {0}"),
    OF("sheave", sheave0, 3, "m", "boom-point sheave in {0}"),
    OF("bucket_force", F5, 2, "N", "force on the bucket Fx5 (cutting dir.), Fz5 (handle dir.)"),
    OF("dig_forces", dig_forces, 8, "N",
       "f1 f2 f3 f4 teeth lip fpx fpz (thesis Eq. 6.18–6.28, docs/models.md S6)"),
    OF("payload", payload, 1, "kg", "material in the bucket"),
    OF("fill", lambda, 1, "1", "fill fraction λ = s/D"),
    OF("phase", phase, 1, "1", "dig phase: 0 empty, 1 digging, 2 loaded, 3 dumping"),
    OF("in_pile", in_pile, 1, "1", "1 while the bucket is inside the muck pile"),
    OF("digging", digging, 1, "1", "digging condition 0 easy, 1 hard"),
    OF("autopilot_phase", ap_phase, 1, "1",
       "0 swing empty, 1 approach, 2 dig, 3 exit, 4 swing loaded, 5 dump"),
    OF("hdi", hdi, 1, "1", "hoist diggability index of the last dig (HVDI·HCDI)"),
    OF("cdi", cdi, 1, "1", "crowd diggability index of the last dig (CVDI·CCDI)"),
    OF("hvdi", hvdi, 1, "1", "hoist voltage index"),
    OF("hcdi", hcdi, 1, "1", "hoist current index"),
    OF("cvdi", cvdi, 1, "1", "crowd voltage index"),
    OF("ccdi", ccdi, 1, "1", "crowd current index"),
    OF("digs", n_digs, 1, "1", "completed dig phases"),
    OF("pile_toe", pile_origin0, 3, "m", "pile toe (work-site origin {6}) in {0}"),
    OF("pile_beta", pile_beta, 1, "rad", "pile face angle of repose"),
    OF("pile_height", pile_height, 1, "m", "bench height above the toe"),
    OF("L1", L1, 1, "m", "swing axis to boom foot"),
    OF("L2", L2, 1, "m", "boom foot to shipper shaft"),
    OF("L3", L3, 1, "m", "shipper shaft to handle axis"),
    OF("boom_length", boom_len, 1, "m", "boom foot to boom point"),
    OF("d4_max", d4_max, 1, "m", "crowd extension limit (for drawing the handle)"),
    OF("payload_max", payload_max, 1, "kg", "payload of a full bucket"),
};

const fs_model fs_shovel_model = {
    .name = "shovel",
    .params_size = sizeof(fs_shovel_params),
    .state_size = sizeof(fs_shovel_state),
    .command_size = sizeof(fs_shovel_command),
    .obs_size = sizeof(fs_shovel_obs),
    .params_default = m_params_default,
    .params_set = m_params_set,
    .params_finalize = m_params_finalize,
    .state_init = m_state_init,
    .command_neutral = m_command_neutral,
    .hold = m_hold,
    .step = m_step,
    .observe = m_observe,
    .link_frames = m_link_frames,
    .command_fields = CMD_FIELDS,
    .n_command_fields = sizeof CMD_FIELDS / sizeof CMD_FIELDS[0],
    .obs_fields = OBS_FIELDS,
    .n_obs_fields = sizeof OBS_FIELDS / sizeof OBS_FIELDS[0],
    .fault_kinds = fs_sh_fault_kinds,
    .n_fault_kinds = FS_SH_N_FAULTS,
    .fault = m_fault,
};
