# The shovel model against the validation table (docs/models.md S11) and conservation laws.
fs_unit_test(test_shovel_kinematics test_shovel_kinematics.c LIBS fs_shovel)
fs_unit_test(test_shovel_dynamics test_shovel_dynamics.c LIBS fs_shovel)
fs_unit_test(test_shovel_drives test_shovel_drives.c LIBS fs_shovel)
fs_unit_test(test_shovel_model test_shovel_model.c LIBS fs_shovel)
fs_unit_test(test_shovel_fast_step test_shovel_fast_step.c LIBS fs_shovel)
fs_unit_test(test_shovel_validation test_shovel_validation.c LIBS fs_shovel)
fs_unit_test(test_shovel_ident test_shovel_ident.c LIBS fs_shovel fs_ident)
# The CLI, black box: results against the documented values (docs/models.md S11),
# bad input against the contract.
add_test(NAME shovel_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
                                  $<TARGET_FILE:fieldsim-model>)
set_tests_properties(shovel_cli PROPERTIES LABELS cli TIMEOUT 300)
# identify / spectrum from an MCAP recording made by the engine's recorder,
# against the known input and against the same run as CSV.
add_executable(record-shovel-run record_shovel_run.c)
target_link_libraries(record-shovel-run PRIVATE fs_record_session fs_modeltool_util fs_shovel m)
add_test(NAME shovel_ident_mcap
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ident_mcap_test.sh $<TARGET_FILE:record-shovel-run>
                 $<TARGET_FILE:fieldsim-model> ${CMAKE_CURRENT_BINARY_DIR}/ident_mcap)
set_tests_properties(shovel_ident_mcap PROPERTIES LABELS "cli;record" TIMEOUT 300)
# identify --mle from a recording: the shovel's hoist drive on a bench,
# recorded by the engine's recorder, against its known coefficients.
add_executable(record-drive-run record_drive_run.c)
target_link_libraries(record-drive-run PRIVATE fs_record_session fs_shovel m)
add_test(NAME shovel_ident_mle_mcap
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ident_mle_mcap_test.sh
                 $<TARGET_FILE:record-drive-run> $<TARGET_FILE:fieldsim-model>
                 ${CMAKE_CURRENT_BINARY_DIR}/ident_mle_mcap)
set_tests_properties(shovel_ident_mle_mcap PROPERTIES LABELS "cli;record" TIMEOUT 300)
fs_unit_test(test_shovel_faults test_shovel_faults.c LIBS fs_shovel)
