# DDS tests (all also run under ASan+UBSan: label unit; test_dds_api under
# TSan too: label threaded). Loopback only (config/cyclonedds.xml), a private domain id per
# test process (claimed by a lock file: dds_test.h, dds_domain.h).
set(FS_DDS_TEST_ENV "CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/config/cyclonedds.xml")

fs_unit_test(test_dds_fields test_dds_fields.c LIBS fs_idl fs_catalog LABELS unit dds)
target_include_directories(test_dds_fields PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The workers-to-publisher queue of the DDS adapter (no DDS traffic).
fs_unit_test(test_dds_pubq test_dds_pubq.c LIBS fs_dds LABELS unit threaded dds)
target_include_directories(test_dds_pubq PRIVATE ${CMAKE_SOURCE_DIR}/server/dds)

# Cyclone's free lists are full once the adapter exists (heap, glibc's count).
fs_unit_test(test_dds_freelists test_dds_freelists.c LIBS fs_dds fs_dds_client LABELS unit dds)
target_include_directories(test_dds_freelists PRIVATE ${CMAKE_SOURCE_DIR}/server/dds
                                                      ${CMAKE_CURRENT_SOURCE_DIR})
# ddsi_serdata.h (the receive path's constructor) pulls in ddsrt's GNU asm atomics.
set_target_properties(test_dds_freelists PROPERTIES C_EXTENSIONS ON)
set_tests_properties(test_dds_freelists PROPERTIES ENVIRONMENT "${FS_DDS_TEST_ENV}" TIMEOUT 60)

fs_unit_test(test_dds_api test_dds_api.c LIBS fs_dds fs_dds_client LABELS unit threaded dds)
set_tests_properties(test_dds_api PROPERTIES TIMEOUT 120 ENVIRONMENT
  "${FS_DDS_TEST_ENV};TSAN_OPTIONS=halt_on_error=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")

# States are written only when a reader can receive them (the gateway's own
# client does not match its server's writers).
fs_unit_test(test_dds_unread test_dds_unread.c LIBS fs_dds fs_dds_client LABELS unit threaded dds)
set_tests_properties(test_dds_unread PROPERTIES TIMEOUT 60 ENVIRONMENT
  "${FS_DDS_TEST_ENV};TSAN_OPTIONS=halt_on_error=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")

# A client in another process asks once and goes: its reply key must not
# stay in the server's process (the reply writer's history index).
fs_unit_test(test_dds_reply_churn test_dds_reply_churn.c LIBS fs_dds fs_dds_client
             LABELS unit threaded dds)
set_tests_properties(test_dds_reply_churn PROPERTIES TIMEOUT 90 ENVIRONMENT
  "${FS_DDS_TEST_ENV};TSAN_OPTIONS=halt_on_error=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")

# DDS controllers in another process create, lease and command instances
# and go; once the server has destroyed them their keys must be gone from
# the server's process (Cyclone's instance map, and the heap).
fs_unit_test(test_dds_controller_churn test_dds_controller_churn.c LIBS fs_dds fs_dds_client
             LABELS unit threaded dds)
set_tests_properties(test_dds_controller_churn PROPERTIES TIMEOUT 240 ENVIRONMENT
  "${FS_DDS_TEST_ENV};TSAN_OPTIONS=halt_on_error=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")

# OP_RECORD_START / OP_RECORD_STOP: an admin records, an operator may not.
fs_unit_test(test_dds_record test_dds_record.c LIBS fs_dds fs_dds_client fs_record fs_mcap
             LABELS unit threaded dds)
set_tests_properties(test_dds_record PROPERTIES TIMEOUT 120 ENVIRONMENT
  "${FS_DDS_TEST_ENV};TSAN_OPTIONS=halt_on_error=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")

# fieldsimd as its own process, with the shipped controllers and a hostile peer.
fs_unit_test(test_dds_process test_dds_process.c LIBS fs_dds_client LABELS unit dds integration)
target_compile_definitions(test_dds_process PRIVATE
  FS_FIELDSIMD="$<TARGET_FILE:fieldsimd>"
  FS_TRACK="$<TARGET_FILE:fieldsim-forwarder-track>"
  FS_CYCLE="$<TARGET_FILE:fieldsim-shovel-cycle>")
add_dependencies(test_dds_process fieldsimd fieldsim-forwarder-track fieldsim-shovel-cycle)
set_tests_properties(test_dds_process PROPERTIES ENVIRONMENT "${FS_DDS_TEST_ENV}" TIMEOUT 180)

# The generated machine types are byte-compatible with the released ones:
# wire_desc_dump prints each machine descriptor (size, keys, serializer
# program, XTypes type information and mapping), built once against
# idl/fieldsim.idl + wire_v1_machines.idl and once against the generated
# types; the two outputs must be identical.
find_package(CycloneDDS REQUIRED)
set(_v1 ${CMAKE_CURRENT_BINARY_DIR}/wire_v1)
add_custom_command(
  OUTPUT ${_v1}/fieldsim.idl
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_v1}
  COMMAND sh -c [[cat "$0" "$1" > "$2"]] ${CMAKE_SOURCE_DIR}/idl/fieldsim.idl
          ${CMAKE_CURRENT_SOURCE_DIR}/wire_v1_machines.idl ${_v1}/fieldsim.idl
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/fieldsim.idl ${CMAKE_CURRENT_SOURCE_DIR}/wire_v1_machines.idl
  VERBATIM)
add_custom_command(
  OUTPUT ${_v1}/fieldsim.c ${_v1}/fieldsim.h
  COMMAND idlc -o${_v1} ${_v1}/fieldsim.idl
  DEPENDS ${_v1}/fieldsim.idl
  VERBATIM)
set_source_files_properties(${_v1}/fieldsim.c PROPERTIES COMPILE_OPTIONS "-Wno-error")
add_executable(wire_desc_dump_v1 wire_desc_dump.c ${_v1}/fieldsim.c)
target_include_directories(wire_desc_dump_v1 PRIVATE ${_v1})
target_link_libraries(wire_desc_dump_v1 PRIVATE CycloneDDS::ddsc)
add_executable(wire_desc_dump_gen wire_desc_dump.c)
target_link_libraries(wire_desc_dump_gen PRIVATE fs_idl)
# ddsi_cdrstream.h pulls in ddsrt's atomics, which use GNU asm.
set_target_properties(wire_desc_dump_v1 wire_desc_dump_gen PROPERTIES C_EXTENSIONS ON)
add_test(NAME dds_wire_compat
         COMMAND sh -c "$<TARGET_FILE:wire_desc_dump_v1> > v1.txt && $<TARGET_FILE:wire_desc_dump_gen> > gen.txt && diff -u v1.txt gen.txt"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(dds_wire_compat PROPERTIES LABELS "unit;dds")

# A hostile peer on a domain without DDS Security (fieldsimd as a process).
fs_unit_test(test_dds_hostile test_dds_hostile.c LIBS fs_dds_client LABELS unit dds integration)
target_compile_definitions(test_dds_hostile PRIVATE FS_FIELDSIMD="$<TARGET_FILE:fieldsimd>")
add_dependencies(test_dds_hostile fieldsimd)
set_tests_properties(test_dds_hostile PROPERTIES ENVIRONMENT "${FS_DDS_TEST_ENV}" TIMEOUT 180)

# DDS Security on (PKI from scripts/make-pki.sh in a temporary directory):
# roles enforced, foreign and unsecured peers shut out.
fs_unit_test(test_dds_secure test_dds_secure.c LIBS fs_dds_client LABELS dds integration)
target_compile_definitions(test_dds_secure PRIVATE
  FS_FIELDSIMD="$<TARGET_FILE:fieldsimd>"
  FS_TRACK="$<TARGET_FILE:fieldsim-forwarder-track>"
  FS_SELF="$<TARGET_FILE:test_dds_secure>"
  FS_MAKE_PKI="${CMAKE_SOURCE_DIR}/scripts/make-pki.sh"
  FS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_dds_secure fieldsimd fieldsim-forwarder-track)
set_tests_properties(test_dds_secure PROPERTIES ENVIRONMENT "${FS_DDS_TEST_ENV}" TIMEOUT 300)

# fieldsim-ctl record start|stop over DDS against a real fieldsimd.
if(TARGET fieldsimd AND TARGET fieldsim-model)
  add_test(NAME dds_ctl_record
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_ctl_record.py
                   --ctl $<TARGET_FILE:fieldsim-ctl> --fieldsimd $<TARGET_FILE:fieldsimd>
                   --model $<TARGET_FILE:fieldsim-model>)
  set_tests_properties(dds_ctl_record PROPERTIES LABELS "dds;record" TIMEOUT 120)
endif()

# A private domain id per process, claimed by a lock file (dds_domain.h),
# against other processes' claims, the Python tests' among them.
fs_unit_test(test_dds_domain test_dds_domain.c LIBS fs_dds_client LABELS unit dds)
target_compile_definitions(test_dds_domain PRIVATE
                           FS_TEST_COMMON_DIR="${CMAKE_SOURCE_DIR}/tests/common")
set_tests_properties(test_dds_domain PROPERTIES TIMEOUT 60)
