# fieldsim-latency-ws: command-to-state latency for 1..N concurrent
# controllers over WebSocket (default) or DDS (--dds).
find_package(Threads REQUIRED)
add_executable(fieldsim-latency-ws latency_ws.c latency_dds.c)
target_link_libraries(fieldsim-latency-ws PRIVATE fs_wsc fs_rigkit fs_joy_map fs_dds_client
                                                  Threads::Threads)
