/* valves.h — proportional-valve sizing of thesis Eq. 5.49–5.50, 5.80–5.88, docs/models.md F4/thesis
 * Sec. 5.1, Eq. 5.1–5.48, docs/models.md F5 (thesis Sec 5.3, Eq. 5.83–5.88): does a valve pass the
 * flow an actuator needs with the pressure the load leaves for it?
 *
 *   valve pressure drop  Δp_v = (1 − derate)·(P_op − |Δp|) − 2 (Q/k_cv)²
 *                        (the check-valve term only with check valves; one
 *                        check valve on each of the two ports, in series)
 *   valve capacity       Q_v  = c·√Δp_v      at full opening
 *   margin               Q_v − |Q|           adequate if ≥ 0 at every sample
 *
 * The thesis's formula units are kept inside: Q in L/min, Δp in bar, c and
 * k_cv in (L/min)/√bar. The functions take and return SI (Pa, m³/s).
 *
 * Interpretation choices (the thesis is terse): the 10 % line-loss derating
 * scales the pressure left after the actuator, before the check valves take
 * their share — Sec 5.3 derates "these estimates", the valve drops of
 * Eq. 5.83–5.85 (P_op − |Δp|), by 10 % "to allow for pressure drops in the
 * transmission lines", and the check valves come later (Sec 5.3.1) as a
 * drop of their own in series. This is the one home of the formula: the
 * sizing (profile.c) and the model's published valve_dp (fw_model.c) both
 * call fs_valve_dp. When Δp_v < 0 the load needs more than
 * the supply gives and the capacity is taken as −c·√|Δp_v|, so the margin
 * stays continuous and negative (inadequate) even at zero flow.
 *
 * Ownership: plain values. Threading: pure, reentrant.
 */
#ifndef FS_FORWARDER_VALVES_H
#define FS_FORWARDER_VALVES_H

#define FS_LPM 1.6666666666666667e-5 /* 1 L/min in m³/s */
#define FS_BAR 1.0e5                 /* 1 bar in Pa */

#define FS_VALVE_C_DEFAULT 16.41 /* (L/min)/√bar, Sec 5.3 (thesis) */
#define FS_VALVE_K_CHECK   61.0  /* (L/min)/√bar, Sec 5.3.1 (thesis) */
#define FS_VALVE_P_OP_DEFAULT                                                                      \
    250e5 /* Pa, DEFAULT (thesis Sec. 5.2.1–5.3.1, Table 5.1, docs/models.md F2) */
#define FS_VALVE_LINE_LOSS_10PC 0.10 /* Sec 5.3 "decrease by 10%" */

typedef struct fs_valve_spec {
    double c;           /* valve coefficient at full opening [(L/min)/√bar] */
    double k_check;     /* check-valve coefficient [(L/min)/√bar] */
    int check_valves;   /* nonzero: two check valves in series with the valve */
    double p_supply;    /* P_op, constant supply pressure [Pa] */
    double line_derate; /* fraction of P_op − |Δp| lost in the lines (0 … <1) */
} fs_valve_spec;

/* The thesis valve: c = 16.41, k = 61, P_op = 250 bar, no check valves, no
 * derating. */
fs_valve_spec fs_valve_spec_default(void);

/* 0 if usable (finite, c > 0, k_check > 0, p_supply > 0, 0 ≤ derate < 1). */
int fs_valve_spec_check(const fs_valve_spec *v);

/* Valve pressure drop [Pa] for an actuator load pressure dp_load [Pa]
 * (either sign) and flow q [m³/s] (either sign). */
double fs_valve_dp(const fs_valve_spec *v, double dp_load, double q);

/* Flow the fully open valve passes at a valve pressure drop [m³/s]; negative
 * (see above) when dp_valve < 0. */
double fs_valve_capacity(const fs_valve_spec *v, double dp_valve);

/* Capacity − |q| [m³/s] at one operating point. */
double fs_valve_margin(const fs_valve_spec *v, double dp_load, double q);

/* Running verdict over the samples of a trajectory for one actuator. */
typedef struct fs_valve_verdict {
    int n;                  /* samples seen */
    double min_margin;      /* smallest capacity − |Q| [m³/s] */
    double t_min_margin;    /* when [s] */
    double dp_valve_at_min; /* valve Δp at that sample [Pa] */
    double peak_flow;       /* max |Q| [m³/s] */
    double peak_dp_load;    /* max |Δp| of the actuator [Pa] */
    double min_dp_valve;    /* smallest valve Δp [Pa] */
    int adequate;           /* 1 while every sample has margin ≥ 0 */
} fs_valve_verdict;

void fs_valve_verdict_init(fs_valve_verdict *r);
void fs_valve_verdict_add(fs_valve_verdict *r, const fs_valve_spec *v, double t, double dp_load,
                          double q);

#endif
