/* wire_tables.c — the machine-specific members of the IDL types, by name
 * (must list exactly the members after `hdr` in idl/fieldsim.idl, in order;
 * tests/dds/test_dds_fields checks them against the models' field tables). */
#include "wire.h"

#define F64(S, m)                                                                                  \
    {                                                                                              \
#m, FS_FIELD_F64, offsetof(S, m), sizeof(((S *)0)->m) / sizeof(double), "", ""             \
    }
#define U32(S, m)                                                                                  \
    {                                                                                              \
#m, FS_FIELD_U32, offsetof(S, m), sizeof(((S *)0)->m) / sizeof(uint32_t), "", ""           \
    }

#define FS fieldsim_ForwarderState
static const fs_field forwarder_state[] = {
    F64(FS, base),           F64(FS, base_rate),   F64(FS, q),          F64(FS, qd),
    F64(FS, setpoint),       F64(FS, tau),         F64(FS, tire_force), F64(FS, tip),
    F64(FS, tip_speed),      F64(FS, grapple),     F64(FS, piston),     F64(FS, piston_rate),
    F64(FS, actuator_force), F64(FS, dp),          F64(FS, p_a),        F64(FS, p_b),
    F64(FS, flow),           F64(FS, valve_dp),    F64(FS, power),      F64(FS, spool),
    F64(FS, frames),         F64(FS, energy),      F64(FS, tree_mass),  U32(FS, variant),
    U32(FS, control),        U32(FS, limit_flags), U32(FS, fault),
};
#undef FS
#define FC fieldsim_ForwarderCommand
static const fs_field forwarder_command[] = {
    F64(FC, axis),      F64(FC, setpoint),  F64(FC, torque),
    F64(FC, tree_mass), U32(FC, cartesian), U32(FC, reset),
};
#undef FC
#define SS fieldsim_ShovelState
static const fs_field shovel_state[] = {
    F64(SS, q),
};
#undef SS
#define SC fieldsim_ShovelCommand
static const fs_field shovel_command[] = {
    F64(SC, placeholder),
};
#undef SC

#define N(a) (unsigned)(sizeof(a) / sizeof((a)[0]))

const fs_wire_types fs_wire_machines[FS_WIRE_N_MACHINES] = {
    {"forwarder", &fieldsim_ForwarderState_desc, &fieldsim_ForwarderCommand_desc,
     "fieldsim_ForwarderState", "fieldsim_ForwarderCommand", sizeof(fieldsim_ForwarderState),
     sizeof(fieldsim_ForwarderCommand), offsetof(fieldsim_ForwarderState, instance),
     offsetof(fieldsim_ForwarderState, hdr), offsetof(fieldsim_ForwarderCommand, instance),
     offsetof(fieldsim_ForwarderCommand, hdr), forwarder_state, N(forwarder_state),
     forwarder_command, N(forwarder_command)},
    {"shovel", &fieldsim_ShovelState_desc, &fieldsim_ShovelCommand_desc, "fieldsim_ShovelState",
     "fieldsim_ShovelCommand", sizeof(fieldsim_ShovelState), sizeof(fieldsim_ShovelCommand),
     offsetof(fieldsim_ShovelState, instance), offsetof(fieldsim_ShovelState, hdr),
     offsetof(fieldsim_ShovelCommand, instance), offsetof(fieldsim_ShovelCommand, hdr),
     shovel_state, N(shovel_state), shovel_command, N(shovel_command)},
};
