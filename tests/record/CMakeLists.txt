# Recording: the MCAP writer/reader against each other and against the
# independent reader @mcap/core (node), the recorder and replay.
if(NOT TARGET fs_mcap)
  return()
endif()
fs_unit_test(test_mcap_roundtrip test_mcap_roundtrip.c LIBS fs_mcap LABELS unit)
target_compile_definitions(test_mcap_roundtrip PRIVATE _GNU_SOURCE)

if(NOT TARGET PkgConfig::JANSSON)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
endif()
add_executable(mcap-samples mcap_samples.c)
target_link_libraries(mcap-samples PRIVATE fs_mcap PkgConfig::JANSSON)
target_compile_definitions(mcap-samples PRIVATE _GNU_SOURCE)

find_program(FS_NODE node)
find_program(FS_NPM npm)
if(FS_NODE AND FS_NPM)
  add_test(NAME record_mcap_node_reader
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:mcap-samples>
                   ${CMAKE_CURRENT_BINARY_DIR}/node)
  set_tests_properties(record_mcap_node_reader PROPERTIES LABELS "node" TIMEOUT 300)
else()
  message(STATUS "record_mcap_node_reader skipped: needs node and npm")
endif()
