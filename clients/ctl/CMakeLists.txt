# fieldsim-ctl: list, create, control and watch instances over DDS.
add_executable(fieldsim-ctl ctl.c)
target_link_libraries(fieldsim-ctl PRIVATE fs_dds_client)
