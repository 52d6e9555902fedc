# Tests of the operator stations and rigs (clients/joystick, clients/wsc,
# clients/soak, clients/latency_ws).
if(TARGET fs_joy_map)
  fs_unit_test(test_joy_map test_joy_map.c LIBS fs_joy_map LABELS unit)
  target_compile_definitions(test_joy_map PRIVATE FS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
if(TARGET fs_rigkit)
  fs_unit_test(test_rig_stats test_rig_stats.c LIBS fs_rigkit LABELS unit)
endif()
