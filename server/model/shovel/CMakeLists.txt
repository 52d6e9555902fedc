# fs_shovel: the P&H 2300XPA electric shovel model (docs/models.md, Shovel).
add_library(fs_shovel STATIC
  shovel.c
  shovel_arm.c
  shovel_arx.c
  shovel_autopilot.c
  shovel_body.c
  shovel_ctrl.c
  shovel_cycle.c
  shovel_dig.c
  shovel_frames.c
  shovel_faults.c
  shovel_held_rk4.c
  shovel_kin.c
  shovel_motor.c
  shovel_params.c
  shovel_signal.c
  shovel_step.c
  shovel_trans.c)
target_link_libraries(fs_shovel PUBLIC fs_core)
set_target_properties(fs_shovel PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The step is hot (docs/benchmarks.md, Shovel model step): -O3 peels the short
# fixed-size loops over the three drives; -fno-math-errno lets sqrt be one
# instruction. Neither reorders floating-point operations (ISO C: no
# contraction), so results are the same bits.
target_compile_options(fs_shovel PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3> -fno-math-errno)
