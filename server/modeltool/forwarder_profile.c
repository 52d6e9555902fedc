/* forwarder_profile.c — `fieldsim-model forwarder profile` and `size-valves`:
 * the inverse-dynamics profile of thesis Sec. 5.2–5.3, docs/models.md F5 test trajectory (or one
 * given as JSON) as CSV, and the valve-sizing verdict of thesis Eq. 5.49–5.50, 5.80–5.88,
 * docs/models.md F4 for a load, a tilt and a supply pressure (all three thesis cases by default)
 * — on the 3-dof profile, a simulated run of the 5/6/8-dof machine, or a recorded session
 * (fw_sizing.h).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "forwarder/profile.h"
#include "forwarder_verbs.h"
#include "fw_sizing.h"
#include "json_util.h"

static const double DEG = M_PI / 180.0;

static void help(int sizing)
{
    printf("usage: fieldsim-model forwarder %s [options]\n", sizing ? "size-valves" : "profile");
    printf("  --case no-load|loaded|tilted   a thesis case (Sec 5.2.3)%s\n",
           sizing ? "; default: all three" : "; default loaded");
    printf("  --load-kg M --roll-deg R --pitch-deg P   override the case's load and tilt\n"
           "  --traj FILE.json   {\"kind\": \"quintic\"|\"cubic\"|\"trapezoid\", \"tf\": s,\n"
           "                      \"level\": \"piston\"|\"joint\", \"start\": [3], \"end\": [3]}\n"
           "                     (swing in rad; boom, stick in m (piston) or rad (joint));\n"
           "                     default: thesis Sec. 5.2–5.3, docs/models.md F5 (quintic, 12 s, "
           "full strokes, swing 0→90°)\n"
           "  --samples N        samples over [0, tf] (default tf/0.01 + 1)\n"
           "  --p-op-bar P       supply pressure (default the parameter p_supply)\n"
           "  --check-valves 0|1 check valves on the actuator ports (default the parameter)\n"
           "  --line-loss        derate the valve pressure drop by 10 %% (Sec 5.3)\n"
           "  --valve-c C        valve coefficient at full opening [(L/min)/sqrt(bar)]\n"
           "  --replay           also feed the torques open-loop into the forward dynamics\n"
           "                     (RKN, h = 0.01 s) and report the largest deviation (T18)\n"
           "  -o FILE            %s\n%s%s",
           sizing ? "write the |Q| / valve-dp curves as CSV to FILE (3-dof profile only)"
                  : "write the CSV to FILE (default stdout; the summary goes to stderr)",
           sizing ? "  --variant 5dof|6dof|8dof   size over a simulated run of that machine: its\n"
                    "                     PD controller follows the trajectory as a moving set-\n"
                    "                     point (step 1 ms, 2 s to settle); loaded = the large\n"
                    "                     tree (545 kg) in the head, tilted = the base rolled\n"
                    "                     (fixed base) or a 20 deg side slope (sprung base)\n"
                    "  --tree-kg M        the tree in the head for those runs\n"
                    "  --mcap FILE        size over a recorded session (fieldsimd's recorder):\n"
                    "                     every recorded state's dp and flow; the valve from\n"
                    "                     the recording's params unless --p-op-bar/--valve-c/\n"
                    "                     --check-valves/--line-loss are given\n"
                    "  --instance ID      the recorded instance (default the first)\n"
                  : "",
           fw_common_help);
}

static int read_traj(fw_cli *c, const char *path, const fs_profile_setup *s, fs_arm_traj *tr)
{
    char err[200];
    json_t *j = fs_json_load(path, err, sizeof err);
    if (!j)
        return fw_fail(c, "%s", err);
    *tr = fs_arm_traj_standard(&s->boom, &s->stick);
    int rc = 0;
    if (!json_is_object(j)) {
        rc = fw_fail(c, "%s: the trajectory must be a JSON object", path);
        goto out;
    }
    const json_t *v = json_object_get(j, "kind");
    if (v && (!json_is_string(v) || fs_traj_kind_parse(json_string_value(v), &tr->kind))) {
        rc = fw_fail(c, "%s: kind must be trapezoid, cubic or quintic", path);
        goto out;
    }
    v = json_object_get(j, "level");
    if (v) {
        const char *l = json_is_string(v) ? json_string_value(v) : "";
        if (strcmp(l, "piston") && strcmp(l, "joint")) {
            rc = fw_fail(c, "%s: level must be piston or joint", path);
            goto out;
        }
        tr->piston_level = !strcmp(l, "piston");
    }
    if (fs_json_opt_number(j, "tf", &tr->tf, err, sizeof err) ||
        (json_object_get(j, "start") &&
         fs_json_numbers(json_object_get(j, "start"), "start", 3, tr->start, err, sizeof err)) ||
        (json_object_get(j, "end") &&
         fs_json_numbers(json_object_get(j, "end"), "end", 3, tr->end, err, sizeof err))) {
        rc = fw_fail(c, "%s: %s", path, err);
        goto out;
    }
    if (fs_arm_traj_check(tr, &s->swing, err, sizeof err))
        rc = fw_fail(c, "%s: %s", path, err);
out:
    json_decref(j);
    return rc;
}

static void csv_header(FILE *f)
{
    fprintf(f, "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,x_b,x_s,xd_b,xd_s,"
               "tau_sw,tau_b,tau_s,tau_motor,f_b,f_s,"
               "dp_sw_bar,dp_b_bar,dp_s_bar,Q_sw_lpm,Q_b_lpm,Q_s_lpm,"
               "dpv_sw_bar,dpv_b_bar,dpv_s_bar,margin_sw_lpm,margin_b_lpm,margin_s_lpm,"
               "P_sw,P_b,P_s,P_total,v_tip\n");
}

static void csv_row(FILE *f, const fs_profile_row *r)
{
    const fs_arm_sample *m = &r->m;
    fprintf(f, "%.6f", r->t);
    const double a[] = {m->q[0],
                        m->q[1],
                        m->q[2],
                        m->qd[0],
                        m->qd[1],
                        m->qd[2],
                        m->qdd[0],
                        m->qdd[1],
                        m->qdd[2],
                        m->x[0],
                        m->x[1],
                        m->xd[0],
                        m->xd[1],
                        r->tau[0],
                        r->tau[1],
                        r->tau[2],
                        r->motor_torque,
                        r->force[0],
                        r->force[1],
                        r->dp[0] / FS_BAR,
                        r->dp[1] / FS_BAR,
                        r->dp[2] / FS_BAR,
                        r->flow[0] / FS_LPM,
                        r->flow[1] / FS_LPM,
                        r->flow[2] / FS_LPM,
                        r->dp_valve[0] / FS_BAR,
                        r->dp_valve[1] / FS_BAR,
                        r->dp_valve[2] / FS_BAR,
                        r->margin[0] / FS_LPM,
                        r->margin[1] / FS_LPM,
                        r->margin[2] / FS_LPM,
                        r->power[0],
                        r->power[1],
                        r->power[2],
                        r->power_total,
                        r->tip_speed};
    for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
        fprintf(f, ",%.9g", a[i]);
    fputc('\n', f);
}

static const char *const act[3] = {"swing", "boom", "stick"};

static void summary(FILE *f, const char *title, const fs_profile_setup *s, const fs_arm_traj *tr,
                    const fs_profile_summary *m)
{
    fprintf(f,
            "%s: load %.0f kg, roll %.1f deg, pitch %.1f deg; %s %s-level trajectory, "
            "tf %.3g s, %d samples\n",
            title, s->load, s->roll / DEG, s->pitch / DEG, fs_traj_kind_name(tr->kind),
            tr->piston_level ? "piston" : "joint", tr->tf, m->n);
    fprintf(
        f, "  torque [N m]           swing [%.0f, %.0f]  boom [%.0f, %.0f]  stick [%.0f, %.0f]\n",
        m->tau_min[0], m->tau_max[0], m->tau_min[1], m->tau_max[1], m->tau_min[2], m->tau_max[2]);
    fprintf(f, "  piston force [kN]      boom [%.1f, %.1f]  stick [%.1f, %.1f]\n",
            m->force_min[0] / 1e3, m->force_max[0] / 1e3, m->force_min[1] / 1e3,
            m->force_max[1] / 1e3);
    fprintf(f, "  max |dp| [bar]         swing %.1f  boom %.1f  stick %.1f\n",
            m->dp_abs_max[0] / FS_BAR, m->dp_abs_max[1] / FS_BAR, m->dp_abs_max[2] / FS_BAR);
    fprintf(f, "  max |Q| [L/min]        swing %.1f  boom %.1f  stick %.1f  total %.1f\n",
            m->flow_abs_max[0] / FS_LPM, m->flow_abs_max[1] / FS_LPM, m->flow_abs_max[2] / FS_LPM,
            m->flow_total_max / FS_LPM);
    fprintf(f, "  peak piston speed      boom %.5f m/s  stick %.5f m/s; swing rate %.5f rad/s\n",
            m->xd_abs_max[0], m->xd_abs_max[1], m->qd_abs_max[0]);
    fprintf(f, "  peak total power       %.1f kW;  peak tip speed %.3f m/s at t = %.2f s\n",
            m->power_total_max / 1e3, m->tip_speed_max, m->t_tip_speed_max);
}

static int valve_report(FILE *f, const fs_profile_setup *s, const fs_profile_summary *m)
{
    const fs_valve_spec *v = &s->valve;
    fprintf(f,
            "  valves: c = %.2f (L/min)/sqrt(bar), P_op = %.0f bar, check valves %s (k = %.0f), "
            "line loss %.0f %%\n",
            v->c, v->p_supply / FS_BAR, v->check_valves ? "yes" : "no", v->k_check,
            100 * v->line_derate);
    int ok = 1;
    for (int i = 0; i < 3; i++) {
        const fs_valve_verdict *r = &m->valve[i];
        fprintf(f, "    %-5s  min margin %7.1f L/min at t = %5.2f s (valve dp %.1f bar)  %s\n",
                act[i], r->min_margin / FS_LPM, r->t_min_margin, r->dp_valve_at_min / FS_BAR,
                r->adequate ? "adequate" : "INADEQUATE");
        ok &= r->adequate;
    }
    return ok;
}

static int sizing_report(FILE *f, const char *title, const fs_fw_sizing *z)
{
    fprintf(f, "%s: %d samples over t = %.3g .. %.3g s\n", title, z->samples, z->t_begin, z->t_end);
    fprintf(f, "  max |dp| [bar]         swing %.1f  boom %.1f  stick %.1f\n",
            z->v[0].peak_dp_load / FS_BAR, z->v[1].peak_dp_load / FS_BAR,
            z->v[2].peak_dp_load / FS_BAR);
    fprintf(f, "  max |Q| [L/min]        swing %.1f  boom %.1f  stick %.1f  total %.1f\n",
            z->v[0].peak_flow / FS_LPM, z->v[1].peak_flow / FS_LPM, z->v[2].peak_flow / FS_LPM,
            z->flow_total_max / FS_LPM);
    if (z->track_err_max > 0)
        fprintf(f, "  tracking               max |q - q_des| %.3g deg\n", z->track_err_max / DEG);
    fs_profile_setup s = {.valve = z->valve};
    fs_profile_summary m = {.valve = {z->v[0], z->v[1], z->v[2]}};
    return valve_report(f, &s, &m);
}

/* size-valves over the 5/6/8-dof machine (simulated) or a recording. */
static int size_runs(fw_cli *c, const char *mcap, double instance, const fs_profile_case *cases,
                     int n_cases, int custom, double tree, double roll, const char *traj_path,
                     int valve_given)
{
    int all_ok = 1;
    if (mcap) {
        fs_fw_sizing z;
        char err[300];
        fs_profile_setup s;
        fs_valve_spec *over = NULL;
        if (valve_given) {
            if (fs_profile_setup_init(&s, &c->p, 0, 0, 0, err, sizeof err))
                return fw_fail(c, "%s", err);
            over = &s.valve;
        }
        if (fs_fw_size_recording(mcap, (uint32_t)instance, over, &z, err, sizeof err))
            return fw_fail(c, "%s", err);
        char title[320];
        if (instance > 0)
            snprintf(title, sizeof title, "recording %s, instance %.0f", mcap, instance);
        else
            snprintf(title, sizeof title, "recording %s, its first instance", mcap);
        all_ok = sizing_report(stdout, title, &z);
    }
    for (int k = 0; !mcap && k < n_cases; k++) {
        fs_fw_params p = c->p;
        double t = cases[k] == FS_PROFILE_NO_LOAD ? 0.0 : FS_FW_SIZING_TREE_LARGE;
        double r = cases[k] == FS_PROFILE_TILTED ? FS_PROFILE_TILT_DEG * DEG : 0.0;
        if (tree >= 0)
            t = tree;
        if (!isnan(roll))
            r = roll * DEG;
        if (r != 0 && p.compliant) {
            p.terrain.kind = FS_FW_GROUND_PLANE; /* a side slope: ascent along +y */
            p.terrain.slope = fabs(r);
            p.terrain.heading = r > 0 ? M_PI / 2 : -M_PI / 2;
        } else if (r != 0) {
            p.tilt_roll = r;
        }
        char err[300];
        fs_profile_setup s;
        if (fs_profile_setup_init(&s, &p, 0, 0, 0, err, sizeof err))
            return fw_fail(c, "%s", err);
        fs_arm_traj tr = fs_arm_traj_standard(&s.boom, &s.stick);
        if (traj_path && read_traj(c, traj_path, &s, &tr))
            return 2;
        fs_fw_sizing z;
        if (fs_fw_size_simulated(&p, &tr, t, 1e-3, 10, 2.0, &z, err, sizeof err))
            return fw_fail(c, "%s", err);
        char title[160];
        snprintf(title, sizeof title,
                 "case %s%s on the %s machine: tree %.0f kg, %s %.1f deg; %s %s-level, tf %.3g s",
                 fs_profile_case_name(cases[k]), custom ? " (overridden)" : "",
                 fw_variant_name(p.variant), t, p.compliant ? "side slope" : "base roll", r / DEG,
                 fs_traj_kind_name(tr.kind), tr.piston_level ? "piston" : "joint", tr.tf);
        all_ok &= sizing_report(stdout, title, &z);
    }
    printf("verdict: %s\n", all_ok ? "adequate (every |Q| lies below c*sqrt(valve dp))"
                                   : "INADEQUATE (some actuator needs more flow than the valve "
                                     "passes)");
    return 0;
}

enum {
    OPT_LINE_LOSS = FS_CLI_VERB_ID,
    OPT_REPLAY,
    OPT_CASE,
    OPT_TRAJ,
    OPT_LOAD_KG,
    OPT_ROLL_DEG,
    OPT_PITCH_DEG,
    OPT_SAMPLES,
    OPT_P_OP_BAR,
    OPT_CHECK_VALVES,
    OPT_VALVE_C,
    OPT_MCAP, /* size-valves only, from here on */
    OPT_INSTANCE,
    OPT_TREE_KG,
};

/* One table for both verbs; the last three are size-valves' own (profile
 * refuses them by name). */
static const struct option options[] = {
    {"line-loss", no_argument, NULL, OPT_LINE_LOSS},
    {"replay", no_argument, NULL, OPT_REPLAY},
    {"case", required_argument, NULL, OPT_CASE},
    {"traj", required_argument, NULL, OPT_TRAJ},
    {"load-kg", required_argument, NULL, OPT_LOAD_KG},
    {"roll-deg", required_argument, NULL, OPT_ROLL_DEG},
    {"pitch-deg", required_argument, NULL, OPT_PITCH_DEG},
    {"samples", required_argument, NULL, OPT_SAMPLES},
    {"p-op-bar", required_argument, NULL, OPT_P_OP_BAR},
    {"check-valves", required_argument, NULL, OPT_CHECK_VALVES},
    {"valve-c", required_argument, NULL, OPT_VALVE_C},
    {"mcap", required_argument, NULL, OPT_MCAP},
    {"instance", required_argument, NULL, OPT_INSTANCE},
    {"tree-kg", required_argument, NULL, OPT_TREE_KG},
    {NULL, 0, NULL, 0},
};

int fw_verb_profile(fw_cli *c, int argc, char **argv)
{
    const int sizing = !strcmp(c->verb, "size-valves");
    const char *case_name = NULL, *traj_path = NULL, *out_path = NULL;
    double load = -1, roll = NAN, pitch = NAN, p_op = NAN, cv = NAN, valve_c = NAN;
    double samples = 0, tree = -1, instance = 0;
    const char *mcap = NULL;
    int line_loss = 0, replay = 0;
    fs_cli_parser g;
    if (fw_begin(c, &g, argc, argv, "o:", options))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = fw_common_option(c, id, g.arg);
        if (r < 0)
            return 2;
        if (r)
            continue;
        const char *v = g.arg;
        if (!sizing && (id == OPT_MCAP || id == OPT_INSTANCE || id == OPT_TREE_KG)) {
            char name[32];
            return fw_fail(c, "%s is an option of size-valves (try --help)",
                           fs_cli_name(&g, id, name, sizeof name));
        }
        switch (id) {
        case FS_CLI_HELP:
            help(sizing);
            return 0;
        case OPT_LINE_LOSS:
            line_loss = 1;
            break;
        case OPT_REPLAY:
            replay = 1;
            break;
        case OPT_CASE:
            case_name = v;
            break;
        case OPT_TRAJ:
            traj_path = v;
            break;
        case 'o':
            out_path = v;
            break;
        case OPT_MCAP:
            mcap = v;
            break;
        case OPT_INSTANCE:
            if (fw_number(c, "--instance", v, 0, 4294967295.0, &instance))
                return 2;
            break;
        case OPT_TREE_KG:
            if (fw_number(c, "--tree-kg", v, 0, 1e5, &tree))
                return 2;
            break;
        case OPT_LOAD_KG:
            if (fw_number(c, "--load-kg", v, 0, 1e5, &load))
                return 2;
            break;
        case OPT_ROLL_DEG:
            if (fw_number(c, "--roll-deg", v, -60, 60, &roll))
                return 2;
            break;
        case OPT_PITCH_DEG:
            if (fw_number(c, "--pitch-deg", v, -60, 60, &pitch))
                return 2;
            break;
        case OPT_SAMPLES:
            if (fw_number(c, "--samples", v, 2, 1e7, &samples))
                return 2;
            break;
        case OPT_P_OP_BAR:
            if (fw_number(c, "--p-op-bar", v, 1, 1e4, &p_op))
                return 2;
            break;
        case OPT_CHECK_VALVES:
            if (fw_number(c, "--check-valves", v, 0, 1, &cv))
                return 2;
            break;
        case OPT_VALVE_C:
            if (fw_number(c, "--valve-c", v, 1e-6, 1e6, &valve_c))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (!isnan(p_op))
        c->p.p_supply = p_op * FS_BAR;
    if (!isnan(cv))
        c->p.check_valves = (int)cv;
    if (!isnan(valve_c))
        c->p.c_valve = valve_c;
    if (line_loss)
        c->p.line_derate = FS_VALVE_LINE_LOSS_10PC;
    if (fw_finalize(c))
        return 2;

    /* Which cases: one named case, a custom load/tilt, or (size-valves) all three. */
    fs_profile_case cases[3] = {FS_PROFILE_NO_LOAD, FS_PROFILE_LOADED, FS_PROFILE_TILTED};
    int n_cases = sizing ? 3 : 1, custom = load >= 0 || tree >= 0 || !isnan(roll) || !isnan(pitch);
    if (!sizing)
        cases[0] = FS_PROFILE_LOADED;
    if (case_name) {
        if (fs_profile_case_parse(case_name, &cases[0]))
            return fw_fail(c, "--case %s: expected no-load, loaded or tilted", case_name);
        n_cases = 1;
    }
    if (custom) {
        n_cases = 1;
        if (!case_name)
            cases[0] = FS_PROFILE_LOADED;
    }

    if (sizing && (mcap || (c->variant_given && c->p.variant != FS_FW_3DOF))) {
        if (out_path || replay || load >= 0 || !isnan(pitch) || samples > 0)
            return fw_fail(c, "-o, --replay, --load-kg, --pitch-deg and --samples are for the "
                              "3-dof profile (use --tree-kg, --roll-deg with a machine)");
        return size_runs(c, mcap, instance, cases, n_cases, custom, tree, roll, traj_path,
                         !isnan(p_op) || !isnan(cv) || !isnan(valve_c) || line_loss);
    }
    FILE *out = NULL;
    if (!sizing || out_path) {
        out = fw_open_out(c, out_path);
        if (!out)
            return 1;
    }
    FILE *text = sizing ? stdout : stderr;
    int all_ok = 1, status = 0;
    for (int k = 0; k < n_cases && !status; k++) {
        /* The case's load and tilt, then any of them the options override. */
        fs_profile_setup s;
        char err[200];
        double L = cases[k] == FS_PROFILE_NO_LOAD ? 0.0 : FS_PROFILE_LOAD_EXTREME;
        double R = cases[k] == FS_PROFILE_TILTED ? FS_PROFILE_TILT_DEG * DEG : 0.0, P = 0.0;
        if (load >= 0)
            L = load;
        if (!isnan(roll))
            R = roll * DEG;
        if (!isnan(pitch))
            P = pitch * DEG;
        int rc = fs_profile_setup_init(&s, &c->p, L, R, P, err, sizeof err);
        if (rc) {
            status = fw_fail(c, "%s", err);
            break;
        }
        fs_arm_traj tr = fs_arm_traj_standard(&s.boom, &s.stick);
        if (traj_path && (status = read_traj(c, traj_path, &s, &tr)))
            break;
        int n = samples > 0 ? (int)samples : (int)lround(tr.tf / 0.01) + 1;
        if (n < 2)
            n = 2;
        fs_profile_summary m;
        fs_profile_summary_init(&m);
        if (out && k == 0)
            csv_header(out);
        for (int i = 0; i < n; i++) {
            fs_profile_row row;
            if (fs_profile_eval(&s, &tr, tr.tf * i / (double)(n - 1), &row)) {
                status =
                    fw_fail(c, "the trajectory leaves the cylinder geometry at t = %g s", row.t);
                break;
            }
            fs_profile_summary_add(&m, &s, &row);
            if (out)
                csv_row(out, &row);
        }
        if (status)
            break;
        char title[64];
        snprintf(title, sizeof title, "case %s%s", fs_profile_case_name(cases[k]),
                 custom ? " (load/tilt overridden)" : "");
        summary(text, title, &s, &tr, &m);
        all_ok &= valve_report(text, &s, &m);
        if (replay) {
            double e;
            if (fs_profile_replay(&s, &tr, 0.01, &e))
                status = fw_fail(c, "open-loop replay failed (M not positive definite)");
            else
                fprintf(text, "  open-loop replay (RKN, h = 0.01 s): max |q - q_des| = %.3g deg\n",
                        e / DEG);
        }
    }
    if (out)
        fw_close_out(out);
    if (!status)
        fprintf(text, "verdict: %s\n",
                all_ok ? "adequate (every |Q| lies below c*sqrt(valve dp))"
                       : "INADEQUATE (some actuator needs more flow than the valve passes)");
    return status;
}
