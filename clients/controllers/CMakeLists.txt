# DDS controller examples (docs/dds.md walks through forwarder_track.c).
add_executable(fieldsim-forwarder-track forwarder_track.c)
target_link_libraries(fieldsim-forwarder-track PRIVATE fs_dds_client fs_catalog m)
add_executable(fieldsim-shovel-cycle shovel_cycle.c)
target_link_libraries(fieldsim-shovel-cycle PRIVATE fs_dds_client m)
