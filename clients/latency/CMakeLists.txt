# fieldsim-latency: command-to-state latency distributions (prints figures;
# not a pass/fail timer).
add_executable(fieldsim-latency latency.c)
target_link_libraries(fieldsim-latency PRIVATE fs_dds_client m)
