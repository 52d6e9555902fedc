/* joy_map.c — the pure gamepad -> command mapping (see joy_map.h). */
#include "joy_map.h"

#include <math.h>
#include <string.h>

/* SDL's own spellings (SDL_GameControllerGetStringForAxis/Button). */
static const char *const AXIS_NAMES[JOY_N_AXES] = {"leftx",  "lefty",       "rightx",
                                                   "righty", "lefttrigger", "righttrigger"};
static const char *const BUTTON_NAMES[JOY_N_BUTTONS] = {"a",
                                                        "b",
                                                        "x",
                                                        "y",
                                                        "back",
                                                        "guide",
                                                        "start",
                                                        "leftstick",
                                                        "rightstick",
                                                        "leftshoulder",
                                                        "rightshoulder",
                                                        "dpup",
                                                        "dpdown",
                                                        "dpleft",
                                                        "dpright",
                                                        "misc1",
                                                        "paddle1",
                                                        "paddle2",
                                                        "paddle3",
                                                        "paddle4",
                                                        "touchpad"};

static int find(const char *const *names, int n, const char *name)
{
    for (int i = 0; name && i < n; i++)
        if (strcmp(names[i], name) == 0)
            return i;
    return JOY_NONE;
}

int joy_axis_from_name(const char *name)
{
    return find(AXIS_NAMES, JOY_N_AXES, name);
}
int joy_button_from_name(const char *name)
{
    return find(BUTTON_NAMES, JOY_N_BUTTONS, name);
}
const char *joy_axis_name(int a)
{
    return a >= 0 && a < JOY_N_AXES ? AXIS_NAMES[a] : "none";
}
const char *joy_button_name(int b)
{
    return b >= 0 && b < JOY_N_BUTTONS ? BUTTON_NAMES[b] : "none";
}

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

double joy_shape(double x, double deadband, double expo)
{
    if (!isfinite(x))
        return 0;
    x = clamp(x, -1, 1);
    double a = fabs(x);
    if (a <= deadband)
        return 0;
    /* Rescale so the output starts at 0 on the edge of the band (no jump)
     * and still reaches 1 at full deflection. */
    double y = (a - deadband) / (1 - deadband);
    y = (1 - expo) * y + expo * y * y * y;
    return x < 0 ? -y : y;
}

void joy_map_reset(joy_map_state *st)
{
    memset(st, 0, sizeof *st);
}

void joy_map_step(const joy_mapping *m, const joy_input *in, double dt, joy_map_state *st,
                  joy_output *out)
{
    memset(out, 0, sizeof *out);
    for (unsigned i = 0; i < m->n_axes && i < JOY_MAX_BINDINGS; i++) {
        const joy_axis_binding *b = &m->axes[i];
        double raw = b->source >= 0 && b->source < JOY_N_AXES ? in->axis[b->source] : 0;
        if (b->minus >= 0 && b->minus < JOY_N_AXES)
            raw -= in->axis[b->minus];
        double y = joy_shape(raw, b->deadband, b->expo) * b->scale;
        if (b->invert)
            y = -y;
        y += b->neutral;
        if (b->rate_limit > 0 && st->primed && dt > 0) {
            double step = b->rate_limit * dt;
            y = clamp(y, st->last[i] - step, st->last[i] + step);
        }
        st->last[i] = y;
        out->value[i] = y;
    }
    for (unsigned i = 0; i < m->n_buttons && i < JOY_MAX_BINDINGS; i++) {
        const joy_button_binding *b = &m->buttons[i];
        int k = b->button;
        if (k < 0 || k >= JOY_N_BUTTONS)
            continue;
        int down = in->button[k] != 0;
        /* Before the first tick nothing was "up": a button held while the
         * station starts is not a press. */
        int edge = st->primed && down && !st->prev_button[k];
        switch (b->kind) {
        case JOY_BTN_EVENT:
            out->events[i] = edge ? 1u : 0u;
            break;
        case JOY_BTN_TOGGLE:
            if (edge)
                st->toggle[i] ^= 1u;
            out->level[i] = st->toggle[i];
            break;
        case JOY_BTN_HOLD:
            out->level[i] = down ? 1u : 0u;
            break;
        }
    }
    /* Edges are judged per button, after every binding saw the same previous
     * state (two bindings may share a button). */
    for (int k = 0; k < JOY_N_BUTTONS; k++)
        st->prev_button[k] = in->button[k] != 0;
    st->primed = 1;
}

void joy_map_neutral(const joy_mapping *m, joy_map_state *st, joy_output *out)
{
    memset(out, 0, sizeof *out);
    for (unsigned i = 0; i < m->n_axes && i < JOY_MAX_BINDINGS; i++) {
        out->value[i] = m->axes[i].neutral;
        st->last[i] = m->axes[i].neutral;
    }
    for (unsigned i = 0; i < m->n_buttons && i < JOY_MAX_BINDINGS; i++)
        if (m->buttons[i].kind == JOY_BTN_TOGGLE)
            out->level[i] = st->toggle[i];
    /* A button still held when the pad comes back is not a new press. */
    memset(st->prev_button, 1, sizeof st->prev_button);
    st->primed = 1;
}
