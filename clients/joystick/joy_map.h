/* joy_map.h — gamepad input -> machine command, as a pure function.
 *
 * A mapping (one per machine, loaded from config/joystick-<machine>.json by
 * joy_mapfile.h) lists
 *   - axis bindings: one element of a continuous command field (e.g.
 *     forwarder "axis"[1] = boom) driven by a gamepad axis, optionally minus
 *     a second one (two triggers make one bipolar axis), with a dead band,
 *     an expo curve, a scale, an inversion and a rate limit;
 *   - button bindings: a press edge increments a command event counter
 *     (shovel "trip", forwarder "reset"), or a button toggles / holds a
 *     u32 command field (forwarder "cartesian").
 *
 * joy_map_step() is a pure function of (mapping, input, dt, previous
 * joy_map_state): it never allocates, locks or touches SDL, so the mapping
 * logic is tested without a gamepad (tests/rigs/test_joy_map.c).
 *
 * Units: axis inputs are normalised, sticks in [-1, 1] (SDL's raw
 * -32768..32767 divided by 32767 and clamped), triggers in [0, 1]; outputs
 * are in the command field's own unit (the machines' joystick fields are
 * dimensionless in [-1, 1]); rate limits are output units per second; dt is
 * seconds.
 * Ownership: plain values, no pointers; copy freely. Threading: none.
 */
#ifndef FS_JOY_MAP_H
#define FS_JOY_MAP_H

#include <stdint.h>

/* Gamepad axes and buttons, in SDL_GameControllerAxis / SDL_GameControllerButton
 * order (joy_pad.c checks the correspondence at compile time). */
enum {
    JOY_AXIS_LEFTX,
    JOY_AXIS_LEFTY,
    JOY_AXIS_RIGHTX,
    JOY_AXIS_RIGHTY,
    JOY_AXIS_TRIGGERLEFT,
    JOY_AXIS_TRIGGERRIGHT,
    JOY_N_AXES
};
#define JOY_N_BUTTONS 21 /* SDL_CONTROLLER_BUTTON_MAX in SDL 2.26 */
#define JOY_NONE      (-1)

#define JOY_MAX_BINDINGS 16
#define JOY_FIELD_MAX    32

typedef struct joy_input {
    double axis[JOY_N_AXES];       /* normalised as above */
    uint8_t button[JOY_N_BUTTONS]; /* 1 = pressed */
} joy_input;

typedef struct joy_axis_binding {
    char field[JOY_FIELD_MAX]; /* command field name, e.g. "axis" */
    unsigned index;            /* element of that field */
    int source;                /* JOY_AXIS_* */
    int minus;                 /* JOY_AXIS_* subtracted from source, or JOY_NONE */
    double deadband;           /* [0, 1): |x| below it is 0; rescaled above (DEFAULT 0.08) */
    double expo;               /* [0, 1]: y = (1-e) x + e x^3 (DEFAULT 0) */
    double scale;              /* output at full deflection (DEFAULT 1) */
    int invert;                /* nonzero: negate (SDL's y axes point down) */
    double rate_limit;         /* max |d out / dt|, units/s; 0 = none (DEFAULT 0) */
    double neutral;            /* output with the stick centred or on loss (DEFAULT 0) */
    char label[JOY_FIELD_MAX]; /* for the status line and docs, e.g. "boom" */
} joy_axis_binding;

typedef enum {
    JOY_BTN_EVENT = 0,  /* each press edge adds one to the event counter `field` */
    JOY_BTN_TOGGLE = 1, /* each press edge flips `field` between 0 and 1 */
    JOY_BTN_HOLD = 2    /* `field` is 1 while held */
} joy_button_kind;

typedef struct joy_button_binding {
    char field[JOY_FIELD_MAX];
    int button; /* 0..JOY_N_BUTTONS-1 */
    joy_button_kind kind;
    char label[JOY_FIELD_MAX];
} joy_button_binding;

typedef struct joy_mapping {
    char machine[JOY_FIELD_MAX];
    unsigned n_axes, n_buttons;
    joy_axis_binding axes[JOY_MAX_BINDINGS];
    joy_button_binding buttons[JOY_MAX_BINDINGS];
    /* The button that arms the station (the mapping's "arm": with every
     * output neutral, a press of it lets commands through; DEFAULT start,
     * as the browser station's). Bound to no command field. */
    int arm_button;
} joy_mapping;

/* What the mapping produced for one tick. */
typedef struct joy_output {
    double value[JOY_MAX_BINDINGS];    /* per axis binding */
    uint32_t events[JOY_MAX_BINDINGS]; /* per button binding: EVENT: press edges this tick */
    uint32_t level[JOY_MAX_BINDINGS];  /* per button binding: TOGGLE/HOLD: current 0/1 */
} joy_output;

/* Memory between ticks (previous outputs for the rate limit, previous
 * buttons for edges, toggle levels). Zero-initialise, or joy_map_reset(). */
typedef struct joy_map_state {
    double last[JOY_MAX_BINDINGS];
    uint8_t prev_button[JOY_N_BUTTONS];
    uint32_t toggle[JOY_MAX_BINDINGS];
    int primed; /* 0 until the first step: the first output is not rate limited from 0 */
} joy_map_state;

/* Shape one raw axis value: dead band (rescaled so the output is continuous
 * and reaches 1 at full deflection), then expo. Input outside [-1, 1] is
 * clamped. Pure. */
double joy_shape(double x, double deadband, double expo);

/* One tick: input -> out, updating st. dt > 0 (s). */
void joy_map_step(const joy_mapping *m, const joy_input *in, double dt, joy_map_state *st,
                  joy_output *out);

/* Every output at its neutral value at once (no rate limit: stopping the
 * machine on a lost pad or server must not be slowed down), events 0,
 * HOLD levels 0; toggles keep their level. The rate limiter restarts from
 * neutral. */
void joy_map_neutral(const joy_mapping *m, joy_map_state *st, joy_output *out);

void joy_map_reset(joy_map_state *st);

/* Names <-> indices, SDL's spelling ("leftx", "righttrigger", "a",
 * "rightshoulder", ...). Return JOY_NONE when unknown. */
int joy_axis_from_name(const char *name);
int joy_button_from_name(const char *name);
const char *joy_axis_name(int axis);
const char *joy_button_name(int button);

#endif
