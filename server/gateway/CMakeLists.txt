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

if(NOT TARGET fs_engine) # the local backend needs the engine
  return()
endif()

file(GLOB FS_GATEWAY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM FS_GATEWAY_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/gw_backend_dds.c
     ${CMAKE_CURRENT_SOURCE_DIR}/gw_backend_multi.c)
add_library(fs_gateway STATIC ${FS_GATEWAY_SOURCES})
target_include_directories(fs_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_gateway PUBLIC fs_engine fs_catalog PkgConfig::LWS PkgConfig::JANSSON
                      Threads::Threads m)
target_link_libraries(fs_gateway PRIVATE fs_paths)
set_target_properties(fs_gateway PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The DDS backend (fieldsimd --gateway-only) when the DDS client library exists.
if(TARGET fs_dds_client)
  target_sources(fs_gateway PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/gw_backend_dds.c
                                    ${CMAKE_CURRENT_SOURCE_DIR}/gw_backend_multi.c)
  target_link_libraries(fs_gateway PUBLIC fs_dds_client)
  target_compile_definitions(fs_gateway PRIVATE FS_GW_HAVE_DDS)
endif()
