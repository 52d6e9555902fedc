# fieldsim-joy: the native gamepad operator station (SDL2 GameController),
# over the WebSocket gateway (default) or DDS.
#   fs_joy_map  the pure mapping + mapping files (no SDL, no network): unit-tested
#   fs_joy      the station (pad, transports, status line), shared with the tests
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)

add_library(fs_joy_map STATIC joy_map.c joy_mapfile.c)
target_include_directories(fs_joy_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_SOURCE_DIR}/server/model)
target_link_libraries(fs_joy_map PUBLIC fs_catalog PkgConfig::JANSSON m)

pkg_check_modules(SDL2 REQUIRED IMPORTED_TARGET sdl2)
set(FS_JOY_SOURCES joy_pad.c joy_station.c joy_ws.c)
if(TARGET fs_dds_client)
  list(APPEND FS_JOY_SOURCES joy_dds.c)
else()
  list(APPEND FS_JOY_SOURCES joy_dds_none.c)
endif()
add_library(fs_joy STATIC ${FS_JOY_SOURCES})
target_link_libraries(fs_joy PUBLIC fs_joy_map fs_wsc PkgConfig::SDL2)
if(TARGET fs_dds_client)
  target_link_libraries(fs_joy PUBLIC fs_dds_client)
endif()

add_executable(fieldsim-joy main.c)
target_link_libraries(fieldsim-joy PRIVATE fs_joy fs_paths)
