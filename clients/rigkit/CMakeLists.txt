# fs_rigkit: what the rigs share — latency percentiles (rig_stats), /proc
# sampling of the server (rig_proc), starting a private fieldsimd (rig_server),
# one gauge from its /metrics page (rig_metrics), a memory trend (rig_trend).
add_library(fs_rigkit STATIC rig_stats.c rig_proc.c rig_server.c rig_metrics.c rig_trend.c)
target_include_directories(fs_rigkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_rigkit PUBLIC fs_wsc fs_dds_client m)
