# fs_mcap: the hand-written MCAP writer and reader (no C MCAP library in
# Debian); zlib for CRC32, libzstd for chunk compression.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
add_library(fs_mcap STATIC ${CMAKE_CURRENT_SOURCE_DIR}/mcap_writer.c
                           ${CMAKE_CURRENT_SOURCE_DIR}/mcap_reader.c)
target_include_directories(fs_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_mcap PUBLIC PkgConfig::ZSTD ZLIB::ZLIB)
set_target_properties(fs_mcap PROPERTIES POSITION_INDEPENDENT_CODE ON)

# fs_record: the recorder (engine tap -> queues -> writer thread -> MCAP)
# and replay (MCAP -> re-simulation, bit-for-bit check).
if(NOT TARGET PkgConfig::JANSSON)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
endif()
add_library(fs_record STATIC ${CMAKE_CURRENT_SOURCE_DIR}/recorder.c
                             ${CMAKE_CURRENT_SOURCE_DIR}/rec_json.c
                             ${CMAKE_CURRENT_SOURCE_DIR}/fmt_double.c
                             ${CMAKE_CURRENT_SOURCE_DIR}/replay.c
                             ${CMAKE_CURRENT_SOURCE_DIR}/live_replay.c)
target_include_directories(fs_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_record PUBLIC fs_mcap fs_engine fs_model PkgConfig::JANSSON
                                       Threads::Threads m)
set_target_properties(fs_record PROPERTIES POSITION_INDEPENDENT_CODE ON)
