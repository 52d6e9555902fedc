# Forwarder model validation: docs/models.md F7 (T and R cases) and the
# model-level properties (inverse ∘ forward dynamics, symmetry, determinism). Fast enough for the default run and ASan.
fs_unit_test(test_fw_dynamics test_fw_dynamics.c LIBS fs_forwarder)
fs_unit_test(test_fw_kinematics test_fw_kinematics.c LIBS fs_forwarder)
fs_unit_test(test_fw_sim test_fw_sim.c LIBS fs_forwarder)
fs_unit_test(test_fw_model test_fw_model.c LIBS fs_forwarder)
fs_unit_test(test_fw_ground test_fw_ground.c LIBS fs_forwarder)
fs_unit_test(test_fw_bogie test_fw_bogie.c LIBS fs_forwarder)
fs_unit_test(test_fw_integrator test_fw_integrator.c LIBS fs_forwarder)
fs_unit_test(test_fw_contact_lin test_fw_contact_lin.c LIBS fs_forwarder)
fs_unit_test(test_fw_faults test_fw_faults.c LIBS fs_forwarder)
fs_unit_test(test_fw_exact test_fw_exact.c LIBS fs_forwarder)
