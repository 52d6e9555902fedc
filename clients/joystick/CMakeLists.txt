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
add_library(fs_joy STATIC joy_pad.c joy_station.c joy_ws.c joy_dds.c)
target_link_libraries(fs_joy PUBLIC fs_joy_map fs_wsc fs_dds_client PkgConfig::SDL2)

add_executable(fieldsim-joy main.c)
target_link_libraries(fieldsim-joy PRIVATE fs_joy fs_paths)
