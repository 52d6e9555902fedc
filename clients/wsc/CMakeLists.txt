# fs_wsc: a small synchronous WebSocket client (wsc.h) and the fieldsim.v1
# protocol client over it (gwc.h), shared by fieldsim-joy, fieldsim-latency
# and fieldsim-soak.
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
add_library(fs_wsc STATIC wsc.c gwc.c)
target_include_directories(fs_wsc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_wsc PUBLIC PkgConfig::JANSSON)
