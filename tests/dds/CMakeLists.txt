# DDS tests: loopback only (config/cyclonedds.xml), a private domain id per
# test process (derived from its pid, see dds_test.h).
if(NOT TARGET fs_dds)
  return()
endif()
set(FS_DDS_TEST_ENV "CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/config/cyclonedds.xml")

fs_unit_test(test_dds_fields test_dds_fields.c LIBS fs_idl fs_machines LABELS unit dds)
target_include_directories(test_dds_fields PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

fs_unit_test(test_dds_api test_dds_api.c LIBS fs_dds fs_dds_client LABELS threaded dds)
set_tests_properties(test_dds_api PROPERTIES ENVIRONMENT "${FS_DDS_TEST_ENV}" TIMEOUT 120)
