# fs_model: the model library. Each machine directory adds its sources.
file(GLOB FS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.c)
add_library(fs_model STATIC ${FS_CORE_SOURCES})
target_include_directories(fs_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_model PUBLIC m)
set_target_properties(fs_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_subdirectory(forwarder)
add_subdirectory(shovel)
