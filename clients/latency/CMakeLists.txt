# fieldsim-latency: the latency rig. Command-to-state latency for 1..N
# concurrent controllers over either transport — WebSocket (latency.c, the
# default) or DDS (latency_dds.c, --dds) — as a table and CSV (prints
# figures; not a pass/fail timer). bench-dds.sh is its DDS benchmark.
find_package(Threads REQUIRED)
# The event loop's timer queue, a library of its own for its unit test.
add_library(fs_lat_timers STATIC lat_timers.c)
target_include_directories(fs_lat_timers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(fieldsim-latency latency.c latency_loop.c latency_dds.c latency_hops.c)
target_link_libraries(fieldsim-latency PRIVATE fs_lat_timers fs_wsc fs_rigkit fs_catalog fs_dds_client
                                               Threads::Threads)
