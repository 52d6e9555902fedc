file(GLOB FS_FORWARDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
if(FS_FORWARDER_SOURCES)
  add_library(fs_forwarder STATIC ${FS_FORWARDER_SOURCES})
  target_link_libraries(fs_forwarder PUBLIC fs_core)
  set_target_properties(fs_forwarder PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # The step is hot (<= 2 us per step at 1 ms, docs/benchmarks.md): -O3 peels the short fixed-size loops;
  # -fno-math-errno lets sqrt be one instruction. Neither changes a result bit
  # (no reassociation, no FMA contraction in ISO C mode).
  target_compile_options(fs_forwarder PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3> -fno-math-errno)
endif()
