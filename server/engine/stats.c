/* stats.c — instance and worker info from the counters the workers keep, and
 * the per-model step-cost estimates used for placement. */
#include "engine_internal.h"

#include <pthread.h>

/* Step cost assumed for a model never measured yet: 10 µs. DEFAULT [P] */
#define UNMEASURED_COST_NS 10000

#define LOAD(x) atomic_load_explicit(&(x), memory_order_relaxed)

void fs_instance_fill_info(const fs_instance *in, fs_instance_info *o)
{
    fs_instance *m = (fs_instance *)in; /* atomics are read-only here */
    o->id = in->id;
    o->model = in->model;
    o->status = (fs_instance_status)LOAD(m->st.status);
    o->worker = in->worker;
    o->step = LOAD(m->st.step);
    o->sim_time = (double)o->step * in->dt;
    o->dt = in->dt;
    o->rtf = fs_bitsd(LOAD(m->ctl.rtf));
    o->publish_hz = fs_bitsd(LOAD(m->ctl.pub_hz));
    o->lockstep = LOAD(m->ctl.lockstep);
    o->lockstep_timeout_s = (double)LOAD(m->ctl.ls_timeout_ns) * 1e-9;
    o->lockstep_fallback = (fs_lockstep_fallback)LOAD(m->ctl.fallback);
    o->lockstep_timeouts = LOAD(m->st.ls_timeouts);
    o->lease_holder = LOAD(m->lease);
    o->hold_reason = (fs_hold_reason)LOAD(m->st.hold_reason);
    o->held_since = (double)LOAD(m->st.held_since_step) * in->dt;
    o->holds = LOAD(m->st.holds);
    o->cmd_seq = LOAD(m->st.cmd_seq);
    o->cmd_client = LOAD(m->st.cmd_client);
    o->commands_received = LOAD(m->cmds_received);
    o->commands_rejected = LOAD(m->cmds_rejected);
    o->commands_applied = LOAD(m->st.applied);
    o->publications = LOAD(m->st.pubs);
    o->late_steps = LOAD(m->st.late);
    o->worst_lateness_s = (double)LOAD(m->st.worst_late_ns) * 1e-9;
    o->slips = LOAD(m->st.slips);
    o->slipped_s = (double)LOAD(m->st.slipped_ns) * 1e-9;
    o->step_cost_s = (double)LOAD(m->st.cost_ns) * 1e-9;
    unsigned sharers = LOAD(in->pblock->sharers);
    o->memory_bytes = in->memory_bytes + in->pblock->bytes / (sharers ? sharers : 1);
}

int fs_engine_worker_info(fs_engine *e, unsigned index, fs_worker_info *o)
{
    if (!e || !o || index >= e->n_workers)
        return FS_EINVAL;
    fs_worker *w = &e->workers[index];
    o->index = index;
    o->n_instances = LOAD(w->n_inst);
    o->load = (double)LOAD(w->load_ppm) * 1e-6;
    o->steps = LOAD(w->steps);
    o->late_steps = LOAD(w->late);
    o->worst_lateness_s = (double)LOAD(w->worst_late_ns) * 1e-9;
    o->slips = LOAD(w->slips);
    o->passes = LOAD(w->passes);
    o->cpu = LOAD(w->cpu);
    return FS_OK;
}

fs_model_cost *fs_model_cost_entry(struct fs_engine *e, const fs_model *m)
{
    fs_model_cost *found = NULL;
    pthread_mutex_lock(&e->cost_mu);
    for (unsigned i = 0; i < FS_MAX_MODELS && !found; i++) {
        const fs_model *have = atomic_load_explicit(&e->costs[i].model, memory_order_acquire);
        if (have == m) {
            found = &e->costs[i];
        } else if (!have) {
            atomic_store_explicit(&e->costs[i].cost_ns, 0, memory_order_relaxed);
            atomic_store_explicit(&e->costs[i].model, m, memory_order_release);
            found = &e->costs[i];
        }
    }
    pthread_mutex_unlock(&e->cost_mu);
    return found;
}

int64_t fs_model_cost_estimate(const fs_model_cost *c)
{
    int64_t v = c ? atomic_load_explicit(&((fs_model_cost *)c)->cost_ns, memory_order_relaxed) : 0;
    return v > 0 ? v : UNMEASURED_COST_NS;
}
