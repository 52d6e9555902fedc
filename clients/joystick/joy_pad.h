/* joy_pad.h — the gamepad side of fieldsim-joy: SDL2 GameController with
 * hot-plug. The first game controller that appears is used; when it goes
 * away the pad reads as disconnected (the station then sends neutral) and
 * the next one plugged in is picked up.
 *
 * Headless use: no window is needed (SDL_INIT_GAMECONTROLLER only, with
 * background joystick events allowed); tests attach an SDL virtual joystick
 * (joy_pad_attach_virtual) and drive it with SDL_JoystickSetVirtualAxis /
 * SDL_JoystickSetVirtualButton.
 *
 * Threading: SDL's joystick API belongs to the thread that called
 * joy_pad_init; use every function from that thread.
 */
#ifndef FS_JOY_PAD_H
#define FS_JOY_PAD_H

#include <stddef.h>

#include "joy_map.h"

typedef struct joy_pad joy_pad;

/* Initialise SDL's game controller subsystem. NULL with a reason in err. */
joy_pad *joy_pad_init(char *err, size_t errlen);
void joy_pad_quit(joy_pad *p);

/* Pump SDL events (hot-plug), then read the current controller into in.
 * Returns 1 when a controller is connected and `in` is valid, 0 when none
 * is (in is zeroed). */
int joy_pad_read(joy_pad *p, joy_input *in);

/* Name of the controller in use ("" when none). */
const char *joy_pad_name(const joy_pad *p);
/* Number of controllers connected so far / removed so far (hot-plug count). */
unsigned joy_pad_plugs(const joy_pad *p);
unsigned joy_pad_unplugs(const joy_pad *p);

/* Tests: attach a virtual game controller with every standard axis and
 * button, all centred (triggers released). Returns its SDL device index, or
 * -1. Detach with SDL_JoystickDetachVirtual(index). */
int joy_pad_attach_virtual(void);

#endif
