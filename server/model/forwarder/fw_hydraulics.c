/* fw_hydraulics.c — valves, chambers, relief, end stops (see fw_hydraulics.h). */
#include "fw_hydraulics.h"

#include <math.h>

#include "fw_kinematics.h"

#define LAMINAR_DP 2.0e5 /* [P] below 2 bar an orifice is treated as laminar */

void fs_fw_hyd_kinematics(const fs_fw_params *p, const double qa[3], const double qad[3],
                          fs_fw_hyd_kin *k)
{
    fs_fw_piston b = fs_fw_boom_piston(p, qa[1]), s = fs_fw_stick_piston(p, qa[2]);
    k->x[0] = qa[0], k->dxdq[0] = 1.0;
    k->x[1] = b.x, k->dxdq[1] = b.dxdq;
    k->x[2] = s.x, k->dxdq[2] = s.dxdq;
    for (int i = 0; i < 3; i++)
        k->xd[i] = k->dxdq[i] * qad[i];
}

void fs_fw_hyd_kinematics_cs(const fs_fw_params *p, const double qa[3], const double c[3],
                             const double s[3], const double qad[3], fs_fw_hyd_kin *k)
{
    fs_fw_piston b = fs_fw_boom_piston_cs(p, c[1], s[1]), st = fs_fw_stick_piston_cs(p, c[2], s[2]);
    k->x[0] = qa[0], k->dxdq[0] = 1.0;
    k->x[1] = b.x, k->dxdq[1] = b.dxdq;
    k->x[2] = st.x, k->dxdq[2] = st.dxdq;
    for (int i = 0; i < 3; i++)
        k->xd[i] = k->dxdq[i] * qad[i];
}

/* The chamber areas from the bores (or the motor's displacement). */
static void areas_of(const fs_fw_params *p, int k, double *area_a, double *area_b)
{
    if (k == 0) {
        *area_a = *area_b = p->motor_disp * p->gear_ratio / (2.0 * M_PI);
        return;
    }
    double bore = k == 1 ? p->bore_b : p->bore_s, rod = k == 1 ? p->rod_b : p->rod_s;
    *area_a = M_PI * bore * bore / 4.0;
    *area_b = *area_a - M_PI * rod * rod / 4.0;
}

/* Where it is hot (every derivative evaluation): finalize's copy, the
 * same numbers (fs_fw_hyd_derive). */
static inline void areas(const fs_fw_params *p, int k, double *area_a, double *area_b)
{
    if (!p->finalized) {
        areas_of(p, k, area_a, area_b);
        return;
    }
    *area_a = p->hyd_area[k][0], *area_b = p->hyd_area[k][1];
}

void fs_fw_hyd_areas(const fs_fw_params *p, int k, double *area_a, double *area_b)
{
    areas(p, k, area_a, area_b);
}

/* Stroke limits of actuator k in its own displacement. */
static void stroke(const fs_fw_params *p, int k, double *lo, double *hi)
{
    if (k == 0)
        *lo = p->q1_min, *hi = p->q1_max;
    else if (k == 1)
        *lo = p->xb_min, *hi = p->xb_max;
    else
        *lo = p->xs_min, *hi = p->xs_max;
}

/* Spring-damper end stop; pushes only, never pulls (no sticking). */
static double end_stop(double x, double xd, double lo, double hi, double kk, double c)
{
    double f = 0.0;
    if (x < lo)
        f = kk * (lo - x) - c * xd;
    else if (x > hi)
        f = kk * (hi - x) - c * xd;
    if ((x < lo && f < 0.0) || (x > hi && f > 0.0))
        f = 0.0;
    return f;
}

void fs_fw_hyd_torques(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double pr[6],
                       double tau[3])
{
    for (int i = 0; i < 3; i++) {
        double aa, ab, lo, hi;
        areas(p, i, &aa, &ab);
        double f = pr[2 * i] * aa - pr[2 * i + 1] * ab;
        if (p->limits) {
            stroke(p, i, &lo, &hi);
            f += i == 0 ? end_stop(k->x[0], k->xd[0], lo, hi, p->stop_k_swing, p->stop_c_swing)
                        : end_stop(k->x[i], k->xd[i], lo, hi, p->stop_k, p->stop_c);
        }
        tau[i] = f * k->dxdq[i]; /* virtual work: τ = f ∂x/∂q */
    }
}

/* Orifice flow for a pressure drop dp with coefficient kc [m³/s/√Pa],
 * signed, laminar near zero so the law has a finite slope. */
static double orifice(double kc, double dp)
{
    double a = fabs(dp);
    double q = a < LAMINAR_DP ? kc * a / sqrt(LAMINAR_DP) : kc * sqrt(a);
    return dp < 0.0 ? -q : q;
}

/* Coefficient of one metering edge (and its check valve) in SI. */
static double edge_coefficient_of(const fs_fw_params *p)
{
    const double lpm_per_sqrt_bar = 1.0e-3 / 60.0 / sqrt(1.0e5); /* -> m³/s/√Pa */
    double ke = M_SQRT2 * p->c_valve * lpm_per_sqrt_bar;
    if (p->check_valves) {
        /* Edge and check in series: Δp = (Q/ke)² + (Q/kc)². */
        double kc = p->k_check * lpm_per_sqrt_bar;
        ke = 1.0 / sqrt(1.0 / (ke * ke) + 1.0 / (kc * kc));
    }
    return ke;
}

static inline double edge_coefficient(const fs_fw_params *p)
{
    return p->finalized ? p->hyd_edge_k : edge_coefficient_of(p);
}

void fs_fw_hyd_derive(fs_fw_params *p)
{
    for (int k = 0; k < 3; k++)
        areas_of(p, k, &p->hyd_area[k][0], &p->hyd_area[k][1]);
    p->hyd_edge_k = edge_coefficient_of(p);
}

/* Valve flows for an edge coefficient ke0 (edge_coefficient(p)) with the
 * pressure ps at the valve's P port (p_supply, or less with a fault). */
static inline void valve_flows(const fs_fw_params *p, double ke0, double ps, double u, double pa,
                               double pb, double *qa, double *qb)
{
    double ke = ke0 * fabs(u);
    if (u >= 0.0) {
        *qa = orifice(ke, ps - pa);         /* P -> A */
        *qb = -orifice(ke, pb - p->p_tank); /* B -> T */
    } else {
        *qa = -orifice(ke, pa - p->p_tank); /* A -> T */
        *qb = orifice(ke, ps - pb);         /* P -> B */
    }
}

void fs_fw_valve_flows(const fs_fw_params *p, double u, double pa, double pb, double *qa,
                       double *qb)
{
    valve_flows(p, edge_coefficient(p), p->p_supply, u, pa, pb, qa, qb);
}

/* Relief to tank above p_supply, make-up from tank below p_tank. */
static double relief_and_makeup(const fs_fw_params *p, double pc)
{
    if (pc > p->p_supply)
        return -p->relief_gain * (pc - p->p_supply);
    if (pc < p->p_tank)
        return p->relief_gain * (p->p_tank - pc);
    return 0.0;
}

void fs_fw_hyd_pressure_rates(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double pr[6],
                              const double u[3], double dpr[6])
{
    const double ps[3] = {p->p_supply, p->p_supply, p->p_supply};
    fs_fw_hyd_pressure_rates_at(p, k, pr, u, ps, dpr);
}

void fs_fw_hyd_pressure_rates_at(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double pr[6],
                                 const double u[3], const double ps[3], double dpr[6])
{
    const double ke0 = edge_coefficient(p); /* once, not per valve */
    double qa[3], qb[3], draw = 0.0;
    for (int i = 0; i < 3; i++) {
        valve_flows(p, ke0, ps[i], u[i], pr[2 * i], pr[2 * i + 1], &qa[i], &qb[i]);
        const double qp = u[i] >= 0.0 ? qa[i] : qb[i]; /* from the supply */
        draw += qp > 0.0 ? qp : 0.0;
    }
    /* Pump flow limit with flow sharing (docs/models.md F17): when the
     * valves together ask for more than the pump gives, every supply flow
     * is cut by the same factor (a post-compensated, load-independent flow
     * sharing block), so simultaneous functions all slow down. */
    if (p->pump_flow_max > 0.0 && draw > p->pump_flow_max) {
        const double f = p->pump_flow_max / draw;
        for (int i = 0; i < 3; i++) {
            double *qp = u[i] >= 0.0 ? &qa[i] : &qb[i];
            if (*qp > 0.0)
                *qp *= f;
        }
    }
    for (int i = 0; i < 3; i++) {
        double aa, ab, lo, hi;
        areas(p, i, &aa, &ab);
        stroke(p, i, &lo, &hi);
        const double pa = pr[2 * i], pb = pr[2 * i + 1];
        double leak = p->leak * (pa - pb); /* across the piston, A -> B */
        const double qai = qa[i] + relief_and_makeup(p, pa) - leak;
        const double qbi = qb[i] + relief_and_makeup(p, pb) + leak;
        /* Swept volumes; a piston driven past its stop keeps a small floor so
         * the chamber stays physical. */
        double va = p->v_line, vb = p->v_line;
        if (i > 0) {
            /* max(x, floor) as fmax gives it (x NaN -> floor), inline */
            const double fl = -0.5 * p->v_line, sa = aa * (k->x[i] - lo), sb = ab * (hi - k->x[i]);
            va += sa > fl ? sa : fl;
            vb += sb > fl ? sb : fl;
        }
        dpr[2 * i] = p->bulk_modulus / va * (qai - aa * k->xd[i]);
        dpr[2 * i + 1] = p->bulk_modulus / vb * (qbi + ab * k->xd[i]);
    }
}

void fs_fw_hyd_hold_pressures(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double tau[3],
                              double p_hold, double pr[6])
{
    for (int i = 0; i < 3; i++) {
        double aa, ab;
        fs_fw_hyd_areas(p, i, &aa, &ab);
        double f = tau[i] / k->dxdq[i];
        if (f >= 0.0) {
            pr[2 * i + 1] = p_hold;
            pr[2 * i] = (f + p_hold * ab) / aa;
        } else {
            pr[2 * i] = p_hold;
            pr[2 * i + 1] = (p_hold * aa - f) / ab;
        }
    }
}
