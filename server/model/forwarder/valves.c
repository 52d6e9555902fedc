/* valves.c — valve pressure drop, capacity and the sizing verdict. See valves.h. */
#include "valves.h"

#include <math.h>

fs_valve_spec fs_valve_spec_default(void)
{
    return (fs_valve_spec){.c = FS_VALVE_C_DEFAULT,
                           .k_check = FS_VALVE_K_CHECK,
                           .check_valves = 0,
                           .p_supply = FS_VALVE_P_OP_DEFAULT,
                           .line_derate = 0.0};
}

int fs_valve_spec_check(const fs_valve_spec *v)
{
    if (!isfinite(v->c) || !isfinite(v->k_check) || !isfinite(v->p_supply) ||
        !isfinite(v->line_derate))
        return -1;
    if (v->c <= 0 || v->k_check <= 0 || v->p_supply <= 0)
        return -1;
    if (v->line_derate < 0 || v->line_derate >= 1)
        return -1;
    return 0;
}

double fs_valve_dp(const fs_valve_spec *v, double dp_load, double q)
{
    double dp = (1.0 - v->line_derate) * (v->p_supply - fabs(dp_load));
    if (v->check_valves) {
        double r = (q / FS_LPM) / v->k_check; /* √bar */
        dp -= 2.0 * r * r * FS_BAR;
    }
    return dp;
}

double fs_valve_capacity(const fs_valve_spec *v, double dp_valve)
{
    double s = sqrt(fabs(dp_valve) / FS_BAR);
    return (dp_valve >= 0 ? 1.0 : -1.0) * v->c * s * FS_LPM;
}

double fs_valve_margin(const fs_valve_spec *v, double dp_load, double q)
{
    return fs_valve_capacity(v, fs_valve_dp(v, dp_load, q)) - fabs(q);
}

void fs_valve_verdict_init(fs_valve_verdict *r)
{
    *r = (fs_valve_verdict){.min_margin = INFINITY, .min_dp_valve = INFINITY, .adequate = 1};
}

void fs_valve_verdict_add(fs_valve_verdict *r, const fs_valve_spec *v, double t, double dp_load,
                          double q)
{
    double dpv = fs_valve_dp(v, dp_load, q);
    double m = fs_valve_capacity(v, dpv) - fabs(q);
    if (m < r->min_margin) {
        r->min_margin = m;
        r->t_min_margin = t;
        r->dp_valve_at_min = dpv;
    }
    if (dpv < r->min_dp_valve)
        r->min_dp_valve = dpv;
    if (fabs(q) > r->peak_flow)
        r->peak_flow = fabs(q);
    if (fabs(dp_load) > r->peak_dp_load)
        r->peak_dp_load = fabs(dp_load);
    if (!(m >= 0))
        r->adequate = 0;
    r->n++;
}
