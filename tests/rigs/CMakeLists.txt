# Tests of the operator stations and rigs (clients/joystick, clients/wsc,
# clients/soak, clients/latency).
fs_unit_test(test_joy_map test_joy_map.c LIBS fs_joy_map LABELS unit)
target_compile_definitions(test_joy_map PRIVATE FS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fs_unit_test(test_rig_stats test_rig_stats.c LIBS fs_rigkit LABELS unit)
fs_unit_test(test_rig_trend test_rig_trend.c LIBS fs_rigkit LABELS unit)
# End to end: fieldsimd on loopback + the station over WebSocket + an SDL
# virtual pad + an independent observer.
fs_unit_test(test_joy_station test_joy_station.c LIBS fs_joy fs_rigkit fs_forwarder
             LABELS integration)
target_compile_definitions(test_joy_station PRIVATE FS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           FIELDSIMD="$<TARGET_FILE:fieldsimd>")
target_include_directories(test_joy_station PRIVATE ${CMAKE_SOURCE_DIR}/server/model/forwarder)
add_dependencies(test_joy_station fieldsimd)
set_tests_properties(test_joy_station PROPERTIES ENVIRONMENT "SDL_VIDEODRIVER=dummy"
                     TIMEOUT 120)

# The 2-minute soak (label "soak"; `make soak` runs the 30-minute one). A
# private fieldsimd on a free port and domain; exits non-zero on loss, a dead
# server, unbounded memory, an accepted malformed message or a stuck
# lock-step instance. Two minutes judge only steep heap growth: the trend
# limit is 5 MB/h here (0.5 MB/h in `make soak`), as the heap is still
# settling and the trend's error is a few MB/h (measured on a loaded
# machine: +4.5 +- 1.7 MB/h, which passes either limit with three errors).
# RSS only within 16 MB here (1 MB in `make soak`): in its first minutes the
# server's RSS still rises as code and buffers are first touched.
add_test(NAME soak_2min
         COMMAND fieldsim-soak --spawn $<TARGET_FILE:fieldsimd> --duration 120 --report 30
                 --fault 4 --life 4,12 --trend-limit 5 --rss-flat-mb 16 --csv soak_2min.csv)
set_tests_properties(soak_2min PROPERTIES LABELS soak TIMEOUT 300)

# The soak's verdict is not vacuous: with its server SIGKILLed 6 s into the
# run, fieldsim-soak must say so (and exit 1).
add_test(NAME soak_detects_server_death
         COMMAND fieldsim-soak --spawn $<TARGET_FILE:fieldsimd> --duration 20 --report 5
                 --fault 2 --life 3,5 --selftest-kill-server 6)
set_tests_properties(soak_detects_server_death PROPERTIES LABELS integration
                     PASS_REGULAR_EXPRESSION "FAIL: the server died"
                     TIMEOUT 120)

fs_unit_test(test_wsc test_wsc.c LIBS fs_wsc LABELS unit)
fs_unit_test(test_lat_timers test_lat_timers.c LIBS fs_lat_timers LABELS unit)

# The latency rig end to end on both transports, a few commands each: exit 0
# means every command was seen applied (none lost). Figures are not judged.
add_test(NAME latency_rig_ws
         COMMAND fieldsim-latency --ws --spawn $<TARGET_FILE:fieldsimd> --clients 1,3
                 --commands 20 --csv latency_rig_ws.csv --samples latency_rig_ws_samples.csv)
# The same with a thread per controller (the rig's other way; the default
# is one event loop for every controller).
add_test(NAME latency_rig_ws_threads
         COMMAND fieldsim-latency --ws --spawn $<TARGET_FILE:fieldsimd> --clients 1,3
                 --commands 20 --thread-per-client)
add_test(NAME latency_rig_dds
         COMMAND fieldsim-latency --dds --spawn $<TARGET_FILE:fieldsimd> --clients 1,3
                 --commands 20 --csv latency_rig_dds.csv)
# The shovel over both transports on a loaded server: the WebSocket side
# takes the machine's fields from list_models (no forwarder-only field names).
add_test(NAME latency_rig_shovel_load
         COMMAND sh -c "$0 --ws --spawn $1 --machine shovel --load 4 --clients 2 --commands 10 && $0 --dds --spawn $1 --machine shovel --load 4 --clients 2 --commands 10"
                 $<TARGET_FILE:fieldsim-latency> $<TARGET_FILE:fieldsimd>)
# The per-hop trace (fieldsimd --trace-hops, fieldsim-latency --hops): every
# command traced once, its hop times in causal order.
add_test(NAME latency_rig_hops
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_latency_hops.py
                 $<TARGET_FILE:fieldsim-latency> $<TARGET_FILE:fieldsimd>)
# The echo floor (fieldsim-latency --echo against tests/gateway's lws_echo):
# every command comes back as its own echo, none lost.
add_test(NAME latency_rig_echo
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_latency_echo.py
                 $<TARGET_FILE:fieldsim-latency> $<TARGET_FILE:lws_echo>)
set_tests_properties(latency_rig_ws latency_rig_ws_threads latency_rig_dds latency_rig_shovel_load latency_rig_hops latency_rig_echo PROPERTIES
                     LABELS integration TIMEOUT 120)
