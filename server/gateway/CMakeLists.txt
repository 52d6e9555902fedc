# fs_gateway: the WebSocket + HTTP gateway (libwebsockets on its own service
# thread, jansson). Talks to simulations through gw_backend.h; the local
# backend links fs_engine.
pkg_check_modules(LWS REQUIRED IMPORTED_TARGET libwebsockets)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
find_package(Threads REQUIRED)

# The message parser alone (pure; no lws, no engine), for the fuzzer and tests.
add_library(fs_gateway_proto STATIC gw_proto.c gw_fields.c gw_error.c)
target_include_directories(fs_gateway_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_SOURCE_DIR}/server/model)
target_link_libraries(fs_gateway_proto PUBLIC fs_instance_options PkgConfig::JANSSON m)

add_library(fs_gateway STATIC
  gw_async.c
  gw_backend_dds.c
  gw_backend_engine.c
  gw_backend_multi.c
  gw_config.c
  gw_conn.c
  gw_directory.c
  gw_dispatch.c
  gw_exercise.c
  gw_fanout.c
  gw_fox_frames.c
  gw_fox_publish.c
  gw_foxglove.c
  gw_http.c
  gw_instructor.c
  gw_idmap.c
  gw_lifecycle.c
  gw_metrics.c
  gw_msg.c
  gw_prom.c
  gw_record.c
  gw_reload.c
  gw_sendq.c
  gw_server.c
  gw_session.c
  gw_trace.c)
target_include_directories(fs_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_gateway PUBLIC fs_gateway_proto fs_engine fs_catalog fs_dds_client PkgConfig::LWS
                                        PkgConfig::JANSSON Threads::Threads m)
target_link_libraries(fs_gateway PRIVATE fs_paths fs_record) # fs_record: the record op
target_link_libraries(fs_gateway PRIVATE fs_thread)          # thread names, rt_priority
target_link_libraries(fs_gateway PRIVATE fs_training_run)     # live exercises (live.h)
set_target_properties(fs_gateway PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The DDS backend (fieldsimd --gateway-only) is always built.
target_compile_definitions(fs_gateway PRIVATE FS_GW_HAVE_DDS)
