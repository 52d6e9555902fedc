# DDS tests (all also run under ASan+UBSan: label unit; test_dds_api under
# TSan too: label threaded). Loopback only (config/cyclonedds.xml), a private domain id per
# test process (derived from its pid, see dds_test.h).
if(NOT TARGET fs_dds)
  return()
endif()
set(FS_DDS_TEST_ENV "CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/config/cyclonedds.xml")

fs_unit_test(test_dds_fields test_dds_fields.c LIBS fs_idl fs_machines LABELS unit dds)
target_include_directories(test_dds_fields PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

fs_unit_test(test_dds_api test_dds_api.c LIBS fs_dds fs_dds_client LABELS unit threaded dds)
set_tests_properties(test_dds_api PROPERTIES TIMEOUT 120 ENVIRONMENT
  "${FS_DDS_TEST_ENV};TSAN_OPTIONS=halt_on_error=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")

# fieldsimd as its own process, with the shipped controllers and a hostile peer.
if(TARGET fieldsimd AND TARGET fieldsim-forwarder-track AND TARGET fieldsim-shovel-cycle)
  fs_unit_test(test_dds_process test_dds_process.c LIBS fs_dds_client LABELS unit dds integration)
  target_compile_definitions(test_dds_process PRIVATE
    FS_FIELDSIMD="$<TARGET_FILE:fieldsimd>"
    FS_TRACK="$<TARGET_FILE:fieldsim-forwarder-track>"
    FS_CYCLE="$<TARGET_FILE:fieldsim-shovel-cycle>")
  add_dependencies(test_dds_process fieldsimd fieldsim-forwarder-track fieldsim-shovel-cycle)
  set_tests_properties(test_dds_process PROPERTIES ENVIRONMENT "${FS_DDS_TEST_ENV}" TIMEOUT 180)
endif()
