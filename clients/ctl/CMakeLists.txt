# fieldsim-ctl: list, create, control and watch instances over DDS.
add_executable(fieldsim-ctl ctl.c ctl_format.c ctl_gateway.c ctl_record.c)
target_link_libraries(fieldsim-ctl PRIVATE fs_dds_client fs_wsc) # fs_wsc: record / replay
