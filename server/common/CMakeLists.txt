# fs_datapath: files shipped beside the programs (config/, the browser
# station), found relative to the executable (datapath.h).
add_library(fs_datapath STATIC datapath.c)
target_include_directories(fs_datapath PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fs_datapath PRIVATE FS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(fs_datapath PROPERTIES POSITION_INDEPENDENT_CODE ON)
