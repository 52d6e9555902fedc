# Offline forwarder tools: cylinder geometry, trajectories, profiles, valve
# sizing (thesis Sec. 5.2.1–5.3.1, Eq. 5.49–5.88; Sec. 5.1, Eq. 5.1–5.48, docs/models.md F4–5, T11–T18, R5, R5b) and the fieldsim-model CLI.
fs_unit_test(test_forwarder_cylinders test_forwarder_cylinders.c LIBS fs_forwarder)
fs_unit_test(test_forwarder_trajectory test_forwarder_trajectory.c LIBS fs_forwarder)
fs_unit_test(test_forwarder_profile test_forwarder_profile.c LIBS fs_forwarder)
fs_unit_test(test_forwarder_urdf test_forwarder_urdf.c LIBS fs_modeltool_util fs_forwarder)
fs_unit_test(test_modeltool_helpers test_modeltool_helpers.c LIBS fs_modeltool_util fs_forwarder)
fs_unit_test(test_forwarder_replay test_forwarder_replay.c LIBS fs_forwarder)
# The CLI, black box: results against the documented values (docs/models.md F7),
# bad input against the contract.
add_test(NAME forwarder_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
                                    $<TARGET_FILE:fieldsim-model>)
set_tests_properties(forwarder_cli PROPERTIES LABELS cli TIMEOUT 300)
# size-valves over the 5/8-dof machine and over a recording by the engine's recorder.
fs_unit_test(test_fw_sizing test_fw_sizing.c LIBS fs_modeltool_util fs_record_session fs_forwarder
             LABELS unit threaded)
set_tests_properties(test_fw_sizing PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
