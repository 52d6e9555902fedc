# fieldsim-latency-ws: command-to-state latency for 1..N concurrent
# controllers over WebSocket (default) or DDS (--dds, through H5's client
# library). H5's fieldsim-latency --dds is the single-controller DDS rig.
find_package(Threads REQUIRED)
set(FS_LAT_SOURCES latency_ws.c)
if(TARGET fs_dds_client)
  list(APPEND FS_LAT_SOURCES latency_dds.c)
else()
  list(APPEND FS_LAT_SOURCES latency_dds_none.c)
endif()
add_executable(fieldsim-latency-ws ${FS_LAT_SOURCES})
target_link_libraries(fieldsim-latency-ws PRIVATE fs_wsc fs_rigkit fs_joy_map Threads::Threads)
if(TARGET fs_dds_client)
  target_link_libraries(fieldsim-latency-ws PRIVATE fs_dds_client)
endif()
