# fs_forwarder: the FERIC forwarder model (docs/models.md, Forwarder).
add_library(fs_forwarder STATIC
  cylinders.c
  fw_bogie.c
  fw_contact.c
  fw_contact_lin.c
  fw_control.c
  fw_dynamics.c
  fw_eval.c
  fw_frames.c
  fw_faults.c
  fw_hydraulics.c
  fw_kinematics.c
  fw_model.c
  fw_params.c
  fw_stability.c
  fw_terrain.c
  profile.c
  trajectory.c
  valves.c)
find_package(GSL REQUIRED) # Debian libgsl-dev: the bogie cubic (fw_bogie.c)
target_link_libraries(fs_forwarder PUBLIC fs_core PRIVATE GSL::gsl)
set_target_properties(fs_forwarder PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The step is hot (<= 2 us per step at 1 ms, docs/benchmarks.md): -O3 peels the
# short fixed-size loops; -fno-math-errno lets sqrt be one instruction. Neither
# changes a result bit (no reassociation, no FMA contraction in ISO C mode).
target_compile_options(fs_forwarder PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3> -fno-math-errno)
