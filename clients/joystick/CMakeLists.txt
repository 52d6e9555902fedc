# fieldsim-joy: the native gamepad operator station (SDL2 GameController),
# over the WebSocket gateway (default) or DDS.
#   fs_joy_map  the pure mapping + mapping files (no SDL, no network): unit-tested
#   fs_joy      the station (pad, transports, status line), shared with the tests
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)

add_library(fs_joy_map STATIC joy_map.c joy_mapfile.c joy_models.c)
target_include_directories(fs_joy_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_SOURCE_DIR}/server/model)
target_link_libraries(fs_joy_map PUBLIC fs_model PkgConfig::JANSSON m)
foreach(machine forwarder shovel)
  file(GLOB _srcs ${CMAKE_SOURCE_DIR}/server/model/${machine}/*.c)
  foreach(_f ${_srcs})
    file(STRINGS ${_f} _hit REGEX "^const fs_model fs_${machine}_model")
    if(_hit)
      string(TOUPPER ${machine} _M)
      target_compile_definitions(fs_joy_map PRIVATE FS_JOY_HAVE_${_M})
    endif()
  endforeach()
endforeach()
