# fieldsimd: the server executable (server/main.c), included from
# server/CMakeLists.txt after engine, dds and gateway, which it links. The
# default configuration config/fieldsimd.json is embedded.

# Embed config/fieldsimd.json as a C string (re-run cmake when it changes).
set(_json ${CMAKE_SOURCE_DIR}/config/fieldsimd.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_json})
file(READ ${_json} _hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," _bytes "${_hex}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/config_default.c
     "/* generated from config/fieldsimd.json by server/fieldsimd.cmake */\n"
     "const char fs_config_default_json[] = {${_bytes} 0x00};\n")

if(NOT TARGET PkgConfig::JANSSON)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
endif()
add_library(fs_config STATIC ${CMAKE_CURRENT_SOURCE_DIR}/config.c
                             ${CMAKE_CURRENT_BINARY_DIR}/config_default.c)
target_include_directories(fs_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_config PUBLIC fs_instance_options PkgConfig::JANSSON m)

add_executable(fieldsimd ${CMAKE_CURRENT_SOURCE_DIR}/main.c ${CMAKE_CURRENT_SOURCE_DIR}/fieldsimd_opts.c
                         ${CMAKE_CURRENT_SOURCE_DIR}/holdlog.c)
target_link_libraries(fieldsimd PRIVATE fs_config fs_engine fs_record fs_catalog fs_dds
                                        fs_dds_client fs_gateway fs_paths fs_training_run
                                        Threads::Threads)
target_compile_definitions(fieldsimd PRIVATE FS_HAVE_DDS FS_HAVE_GATEWAY)
