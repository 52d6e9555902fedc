/* joy_pad.c — SDL2 GameController input with hot-plug (see joy_pad.h). */
#include "joy_pad.h"

#include <SDL2/SDL.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

_Static_assert((int)SDL_CONTROLLER_AXIS_MAX == (int)JOY_N_AXES, "axis order must follow SDL's");
_Static_assert((int)SDL_CONTROLLER_AXIS_TRIGGERRIGHT == (int)JOY_AXIS_TRIGGERRIGHT, "axis order");
_Static_assert(SDL_CONTROLLER_BUTTON_MAX == JOY_N_BUTTONS, "button order must follow SDL's");

struct joy_pad {
    SDL_GameController *gc;
    SDL_JoystickID id; /* instance id of gc, -1 when none */
    unsigned plugs, unplugs;
    char name[128];
};

joy_pad *joy_pad_init(char *err, size_t errlen)
{
    /* No window: joystick events must still flow. */
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_Init(SDL_INIT_GAMECONTROLLER) != 0) {
        snprintf(err, errlen, "SDL_Init: %s", SDL_GetError());
        return NULL;
    }
    joy_pad *p = calloc(1, sizeof *p);
    if (!p) {
        snprintf(err, errlen, "out of memory");
        SDL_Quit();
        return NULL;
    }
    p->id = -1;
    return p;
}

void joy_pad_quit(joy_pad *p)
{
    if (!p)
        return;
    if (p->gc)
        SDL_GameControllerClose(p->gc);
    free(p);
    SDL_Quit();
}

static void open_first(joy_pad *p)
{
    for (int i = 0; i < SDL_NumJoysticks(); i++) {
        if (!SDL_IsGameController(i))
            continue;
        SDL_GameController *gc = SDL_GameControllerOpen(i);
        if (!gc)
            continue;
        p->gc = gc;
        p->id = SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(gc));
        const char *n = SDL_GameControllerName(gc);
        snprintf(p->name, sizeof p->name, "%s", n ? n : "game controller");
        p->plugs++;
        return;
    }
}

int joy_pad_read(joy_pad *p, joy_input *in)
{
    memset(in, 0, sizeof *in);
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
        if (e.type == SDL_CONTROLLERDEVICEREMOVED && p->gc && e.cdevice.which == p->id) {
            SDL_GameControllerClose(p->gc);
            p->gc = NULL;
            p->id = -1;
            p->name[0] = 0;
            p->unplugs++;
        }
    }
    if (p->gc && !SDL_GameControllerGetAttached(p->gc)) {
        SDL_GameControllerClose(p->gc);
        p->gc = NULL;
        p->id = -1;
        p->name[0] = 0;
        p->unplugs++;
    }
    if (!p->gc)
        open_first(p);
    if (!p->gc)
        return 0;
    SDL_GameControllerUpdate();
    for (int a = 0; a < JOY_N_AXES; a++) {
        double v = SDL_GameControllerGetAxis(p->gc, (SDL_GameControllerAxis)a) / 32767.0;
        in->axis[a] = v < -1 ? -1 : v > 1 ? 1 : v;
    }
    for (int b = 0; b < JOY_N_BUTTONS; b++)
        in->button[b] = SDL_GameControllerGetButton(p->gc, (SDL_GameControllerButton)b) ? 1 : 0;
    return 1;
}

const char *joy_pad_name(const joy_pad *p)
{
    return p->name;
}
unsigned joy_pad_plugs(const joy_pad *p)
{
    return p->plugs;
}
unsigned joy_pad_unplugs(const joy_pad *p)
{
    return p->unplugs;
}

int joy_pad_attach_virtual(void)
{
    SDL_VirtualJoystickDesc d;
    SDL_zero(d);
    d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    d.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    d.naxes = SDL_CONTROLLER_AXIS_MAX;
    d.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
    d.name = "fieldsim virtual pad";
    int index = SDL_JoystickAttachVirtualEx(&d);
    if (index < 0)
        return -1;
    /* Raw 0 on a trigger reads as half pressed through the controller
     * mapping (-32768..32767 -> 0..32767): release the triggers. */
    SDL_Joystick *j = SDL_JoystickOpen(index);
    if (j) {
        SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERLEFT, -32768);
        SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERRIGHT, -32768);
        SDL_JoystickClose(j);
    }
    return index;
}
