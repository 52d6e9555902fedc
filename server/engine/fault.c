/* fault.c — injected faults reach the model state at a step boundary, on
 * the instance's worker (the only thread that touches the state), and the
 * recording tap hears each one with its step, so a replay re-applies it
 * where the live run did (fs_engine_fault, engine.h). */
#include "engine_internal.h"

void fs_fault_poll(fs_instance *in)
{
    fs_instance_ctl *c = &in->ctl;
    uint64_t req = atomic_load_explicit(&c->fault_req, memory_order_acquire);
    uint64_t done = atomic_load_explicit(&c->fault_seen, memory_order_relaxed);
    while (done != req) {
        fs_fault f = c->faults[done % FS_FAULT_QUEUE];
        in->model->fault(in->params, in->state, &f);
        in->run.hold_pending = 1; /* the hold's snapshot follows the new state */
        fs_tap_event ev = {.kind = FS_TAP_FAULT, .step = in->run.step, .fault = &f};
        fs_tap_emit(in, &ev);
        done++;
        atomic_store_explicit(&c->fault_seen, done, memory_order_release);
    }
}
