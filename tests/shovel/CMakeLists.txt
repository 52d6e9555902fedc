# The shovel model against the spec's validation table (§11) and conservation laws.
if(TARGET fs_shovel)
  fs_unit_test(test_shovel_kinematics test_shovel_kinematics.c LIBS fs_shovel)
  fs_unit_test(test_shovel_dynamics test_shovel_dynamics.c LIBS fs_shovel)
endif()
if(TARGET fs_shovel)
  fs_unit_test(test_shovel_drives test_shovel_drives.c LIBS fs_shovel)
endif()
