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
    F64(SS, t),
    F64(SS, q),
    F64(SS, qd),
    F64(SS, motor_angle),
    F64(SS, motor_speed),
    F64(SS, current),
    F64(SS, voltage),
    F64(SS, current_reported),
    F64(SS, voltage_reported),
    F64(SS, motor_torque),
    F64(SS, load_torque),
    F64(SS, joint_load),
    F64(SS, speed_ref),
    F64(SS, rope_length),
    F64(SS, bucket),
    F64(SS, bucket_site),
    F64(SS, bucket_velocity_site),
    F64(SS, cut_angle),
    F64(SS, boom_foot),
    F64(SS, saddle),
    F64(SS, handle_axis),
    F64(SS, sheave),
    F64(SS, bucket_force),
    F64(SS, dig_forces),
    F64(SS, payload),
    F64(SS, fill),
    F64(SS, phase),
    F64(SS, in_pile),
    F64(SS, digging),
    F64(SS, autopilot_phase),
    F64(SS, hdi),
    F64(SS, cdi),
    F64(SS, hvdi),
    F64(SS, hcdi),
    F64(SS, cvdi),
    F64(SS, ccdi),
    F64(SS, digs),
    F64(SS, pile_toe),
    F64(SS, pile_beta),
    F64(SS, pile_height),
    F64(SS, L1),
    F64(SS, L2),
    F64(SS, L3),
    F64(SS, boom_length),
    F64(SS, d4_max),
    F64(SS, payload_max),
};
#undef SS
#define SC fieldsim_ShovelCommand
static const fs_field shovel_command[] = {
    F64(SC, axis), F64(SC, direct), U32(SC, mode), U32(SC, trip), U32(SC, digging),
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
