/* options.c — the one rule for instance options that come from outside the
 * process (a config file, a DDS create request, a gateway create), so the
 * three paths accept and refuse exactly the same things and say why in the
 * same words; and the defaults they start from. */
#include "engine.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void fs_instance_options_default(fs_instance_options *o)
{
    memset(o, 0, sizeof *o);
    o->dt = 0.001;
    o->rtf = 1.0;
    o->publish_hz = 50.0;
    o->lockstep_timeout_s = 1.0;
    o->lockstep_fallback = FS_LOCKSTEP_FALLBACK_RUN;
}

static int in_range(double x, double lo, double hi)
{
    return isfinite(x) && x >= lo && x <= hi;
}

int fs_instance_options_check(const fs_instance_options *o, char *why, size_t whylen)
{
    const char *bad = NULL;
    if (!in_range(o->dt, FS_OPT_DT_MIN, FS_OPT_DT_MAX))
        bad = "dt must be in [1e-05, 1] s";
    else if (!(o->rtf == 0.0 || in_range(o->rtf, FS_RTF_MIN, FS_OPT_RTF_MAX)))
        bad = "the real-time factor must be 0 (as fast as possible) or in [0.001, 1000]";
    else if (!(o->publish_hz == 0.0 ||
               in_range(o->publish_hz, FS_OPT_PUBLISH_HZ_MIN, FS_OPT_PUBLISH_HZ_MAX)))
        bad = "publish_hz must be 0 (every step) or in [0.01, 10000] Hz";
    else if (!(o->lockstep_timeout_s == 0.0 ||
               in_range(o->lockstep_timeout_s, FS_OPT_LOCKSTEP_TIMEOUT_MIN,
                        FS_OPT_LOCKSTEP_TIMEOUT_MAX)))
        bad = "lockstep_timeout_s must be 0 (the default) or in [0.001, 3600] s";
    else if (o->lockstep_fallback != FS_LOCKSTEP_FALLBACK_RUN &&
             o->lockstep_fallback != FS_LOCKSTEP_FALLBACK_PAUSE)
        bad = "the lock-step fallback must be run or pause";
    if (!bad)
        return FS_OK;
    if (why && whylen)
        snprintf(why, whylen, "%s", bad);
    return FS_EINVAL;
}
