# Recording: the MCAP writer/reader against each other and against the
# independent reader @mcap/core (node), the recorder and replay.
fs_unit_test(test_mcap_roundtrip test_mcap_roundtrip.c LIBS fs_mcap LABELS unit)
target_compile_definitions(test_mcap_roundtrip PRIVATE _GNU_SOURCE)
fs_unit_test(test_fmt_double test_fmt_double.c LIBS fs_record LABELS unit)

if(NOT TARGET PkgConfig::JANSSON)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
endif()
add_executable(mcap-samples mcap_samples.c)
target_link_libraries(mcap-samples PRIVATE fs_mcap PkgConfig::JANSSON)
target_compile_definitions(mcap-samples PRIVATE _GNU_SOURCE)


add_library(fs_record_session STATIC record_session.c record_run.c)
target_link_libraries(fs_record_session PUBLIC fs_record fs_model)
target_include_directories(fs_record_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
fs_unit_test(test_record_replay test_record_replay.c LIBS fs_record_session PkgConfig::JANSSON
             LABELS unit threaded)
set_tests_properties(test_record_replay PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_executable(record-sample record_sample.c)
target_link_libraries(record-sample PRIVATE fs_record_session PkgConfig::JANSSON)
add_test(NAME record_replay_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/replay_cli.sh $<TARGET_FILE:record-sample>
                 $<TARGET_FILE:fieldsim-model> ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(record_replay_cli PROPERTIES LABELS "record" TIMEOUT 120)

# The independent reader: @mcap/core reads the writer's samples and a real
# recording (record-sample), message for message.
find_program(FS_NODE node)
find_program(FS_NPM npm)
if(FS_NODE AND FS_NPM)
  add_test(NAME record_mcap_node_reader
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_CURRENT_BINARY_DIR}/node
                   $<TARGET_FILE:mcap-samples> $<TARGET_FILE:record-sample>)
  # Both node tests install @mcap/core into the one WORKDIR with `npm ci`,
  # which deletes node_modules first: run side by side on a fresh build
  # (ctest -j2), one wiped the other's install mid-run. One lock, one install.
  set_tests_properties(record_mcap_node_reader PROPERTIES LABELS "node" TIMEOUT 300
                       RESOURCE_LOCK record_node_modules)
  # clients/python's pure-Python MCAP reader and dig-cycle example against
  # @mcap/core (Debian's python3, python3-zstandard, python3-matplotlib).
  add_test(NAME python_mcap_reader
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_python_mcap.sh ${CMAKE_CURRENT_BINARY_DIR}/node
                   $<TARGET_FILE:fieldsim-model> $<TARGET_FILE:record-shovel-run>)
  set_tests_properties(python_mcap_reader PROPERTIES LABELS "node;record" TIMEOUT 300
                       RESOURCE_LOCK record_node_modules)
else()
  message(STATUS "record_mcap_node_reader, python_mcap_reader skipped: need node and npm")
endif()

# The record op of a real fieldsimd over WebSocket, replayed by fieldsim-model.
if(TARGET fieldsimd AND TARGET fs_gateway AND TARGET fieldsim-model AND TARGET fieldsim-ctl)
  find_program(FS_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT FS_DEBIAN_PYTHON)
    find_program(FS_DEBIAN_PYTHON python3 REQUIRED)
  endif()
  add_test(NAME record_ws_fieldsimd
           COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_record_ws.py
                   --fieldsimd $<TARGET_FILE:fieldsimd> --model $<TARGET_FILE:fieldsim-model>
                   --ctl $<TARGET_FILE:fieldsim-ctl>)
  set_tests_properties(record_ws_fieldsimd PROPERTIES LABELS "record;gateway" TIMEOUT 300)
  # The Python client (clients/python) against the same real fieldsimd.
  add_test(NAME python_client
           COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_python_client.py
                   --fieldsimd $<TARGET_FILE:fieldsimd> --model $<TARGET_FILE:fieldsim-model>)
  set_tests_properties(python_client PROPERTIES LABELS "gateway" TIMEOUT 300)
endif()

# fieldsim-model's time series as CSV with units, JSON Lines and MCAP, each
# read by an independent reader (Python csv/json, @mcap/core).
add_executable(series-nonfinite series_nonfinite.c)
target_link_libraries(series-nonfinite PRIVATE fs_modeltool_util)
if(FS_NODE AND FS_NPM)
  add_test(NAME model_output_formats
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_model_output.py
                   --model $<TARGET_FILE:fieldsim-model> --nonfinite $<TARGET_FILE:series-nonfinite>
                   --node ${FS_NODE} --node-dir ${CMAKE_CURRENT_BINARY_DIR}/node-series)
  set_tests_properties(model_output_formats PROPERTIES LABELS "record;node" TIMEOUT 300)
endif()
