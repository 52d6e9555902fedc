/* fw_frames.h — the forwarder's link frames for 3D views (model.h
 * link_frames): base, swing, boom, stick, pin, head and the end point, each
 * in its parent frame, from the same mechanism and body poses the dynamics
 * and observe() use (fw_dynamics.h). Pure; no allocation. Units SI. */
#ifndef FS_FW_FRAMES_H
#define FS_FW_FRAMES_H

#include "forwarder.h"

/* Fill out (room for FS_MAX_LINK_FRAMES) with the frames at o's pose:
 * "base" in the machine's world (bounce and roll/pitch, or the fixed tilt),
 * then the arm links ("swing", "boom", "stick"[, "pin", "head"]) each in
 * the previous one, then "grapple" (5-link arm, frame 6) or "tip" (3-link
 * arm, frame 4) in the last link. Returns the count (5 or 7). */
unsigned fs_fw_link_frames(const fs_fw_params *p, const fs_fw_obs *o, fs_link_frame *out);

#endif
