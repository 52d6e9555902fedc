# Tests of the operator stations and rigs (clients/joystick, clients/wsc,
# clients/soak, clients/latency_ws).
if(TARGET fs_joy_map)
  fs_unit_test(test_joy_map test_joy_map.c LIBS fs_joy_map LABELS unit)
  target_compile_definitions(test_joy_map PRIVATE FS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
if(TARGET fs_rigkit)
  fs_unit_test(test_rig_stats test_rig_stats.c LIBS fs_rigkit LABELS unit)
endif()
# End to end: fieldsimd on loopback + the station over WebSocket + an SDL
# virtual pad + an independent observer.
if(TARGET fs_joy AND TARGET fieldsimd AND TARGET fs_forwarder)
  fs_unit_test(test_joy_station test_joy_station.c LIBS fs_joy fs_rigkit fs_forwarder
               LABELS integration)
  target_compile_definitions(test_joy_station PRIVATE FS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             FIELDSIMD="$<TARGET_FILE:fieldsimd>")
  target_include_directories(test_joy_station PRIVATE ${CMAKE_SOURCE_DIR}/server/model/forwarder)
  add_dependencies(test_joy_station fieldsimd)
  set_tests_properties(test_joy_station PROPERTIES ENVIRONMENT "SDL_VIDEODRIVER=dummy"
                       TIMEOUT 120)
endif()
