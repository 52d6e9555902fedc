# fieldsim-latency-ws: WebSocket command-to-state latency for 1..N concurrent
# controllers (the DDS transport is H5's fieldsim-latency --dds).
find_package(Threads REQUIRED)
add_executable(fieldsim-latency-ws latency_ws.c)
target_link_libraries(fieldsim-latency-ws PRIVATE fs_wsc fs_rigkit Threads::Threads)
