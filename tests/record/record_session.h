/* record_session.h — a scripted operator session on a forwarder and a
 * shovel, recorded by fs_recorder: joystick input from two clients, a
 * lease take-over, pause, step requests, a reset, resume, release. Shared
 * by the replay test and the sample writer for the node reader check. */
#ifndef FS_RECORD_SESSION_H
#define FS_RECORD_SESSION_H

#include <stddef.h>

#include "engine.h"
#include "recorder.h"

/* The models this test knows, by name (a replay lookup). */
const fs_model *fs_test_model(const char *machine);

typedef struct fs_session_result {
    fs_instance_id ids[2];
    unsigned commands_sent;
    fs_recording_info rec;
} fs_session_result;

/* Run the session on a fresh engine and recorder and stop the recording
 * into `path`; state_hz as fs_recorder_start (0 = every step). 0 or -1
 * (reason in err). */
int fs_record_session(const char *path, double state_hz, fs_session_result *out, char *err,
                      size_t errlen);

#endif
