/* fw_hydraulics.h — the hydraulic mode: proportional valves, chambers with
 * oil compressibility, relief and check valves, end stops.
 *
 * The thesis models hydraulics only algebraically and names the hydraulic
 * subsystem as future work (thesis Sec. 5.2.1–5.3.1, Eq. 5.49–5.88, docs/models.md F4, F10); this
 * is that extension, built on the documented valve law. Actuator k: 0 swing motor (through the
 * gear, per swing radian), 1 boom cylinder, 2 stick cylinder. Each has chambers A (extends / swings
 * positive) and B.
 *
 *  valve   a critically centred 4-way spool u ∈ [-1, 1] (first-order lag
 *          spool_tau). Each metering edge passes Q = K u √Δp with
 *          K = √2 c_valve, so the two edges in series reproduce the documented
 *          Q = c_valve u √Δp_v (Eq. 5.88 with docs/models.md F4 proposal); below
 *          2 bar the edge is laminar (linear) so the law is smooth at Δp = 0.
 *  checks  with check_valves, a check valve in series on each port drops
 *          (Q/k_check)² (Sec 5.3.1); with the spool centred no oil passes,
 *          which is what lets the machine hold a load.
 *  chamber ṗ = β/V (Q_in − A ẋ − Q_leak), V = v_line + swept volume.
 *  relief  each chamber vents to tank above p_supply (relief_gain per Pa);
 *          a make-up check feeds it from tank below p_tank (no cavitation).
 *  stops   pistons meet spring-damper end stops at x_min/x_max, the swing at
 *          q1_min/q1_max (only with p->limits).
 *
 * Pure functions; SI units (Pa, m³/s, N, N m).
 */
#ifndef FS_FW_HYDRAULICS_H
#define FS_FW_HYDRAULICS_H

#include "fw_params.h"

/* Actuator displacements and rates from the arm state. */
typedef struct fs_fw_hyd_kin {
    double x[3];    /* q1 [rad], boom and stick piston lengths [m] */
    double xd[3];   /* rates */
    double dxdq[3]; /* 1, ∂x_b/∂q2, ∂x_s/∂q3 [m/rad] */
} fs_fw_hyd_kin;

void fs_fw_hyd_kinematics(const fs_fw_params *p, const double qa[3], const double qad[3],
                          fs_fw_hyd_kin *k);

/* The same with cos, sin of boom and stick given (c[i], s[i] of q_{i+1},
 * i = 1, 2: the arm trig of the dynamics, fs_fw_kin). */
void fs_fw_hyd_kinematics_cs(const fs_fw_params *p, const double qa[3], const double c[3],
                             const double s[3], const double qad[3], fs_fw_hyd_kin *k);

/* The constants of the valves and chambers that the per-stage functions
 * below use, into p->hyd_area and p->hyd_edge_k (fs_fw_params_finalize
 * calls it; unfinalized params have them recomputed per use, to the same
 * bits). */
void fs_fw_hyd_derive(fs_fw_params *p);

/* Chamber areas (A, B) of actuator k; the swing motor's "area" is its
 * displacement per swing radian D n / 2π [m³/rad]. */
void fs_fw_hyd_areas(const fs_fw_params *p, int k, double *area_a, double *area_b);

/* Joint torques (swing, boom, stick) from chamber pressures pr[2k], pr[2k+1]
 * and the end stops. */
void fs_fw_hyd_torques(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double pr[6],
                       double tau[3]);

/* Time derivatives of the six chamber pressures for spool openings u[3]. */
void fs_fw_hyd_pressure_rates(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double pr[6],
                              const double u[3], double dpr[6]);

/* The same with the pressure ps[i] at valve i's P port (a supply fault,
 * fw_faults.h); the relief valves keep p_supply. */
void fs_fw_hyd_pressure_rates_at(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double pr[6],
                                 const double u[3], const double ps[3], double dpr[6]);

/* Flows into chambers A and B of actuator k through the valve (and checks). */
void fs_fw_valve_flows(const fs_fw_params *p, double u, double pa, double pb, double *qa,
                       double *qb);

/* Chamber pressures that hold joint torques tau (swing, boom, stick) with
 * the lower chamber at p_hold: the valve-closed equilibrium. */
void fs_fw_hyd_hold_pressures(const fs_fw_params *p, const fs_fw_hyd_kin *k, const double tau[3],
                              double p_hold, double pr[6]);

#endif
