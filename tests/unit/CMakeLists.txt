fs_unit_test(test_core_linalg test_core_linalg.c)
fs_unit_test(test_core_chain test_core_chain.c)
fs_unit_test(test_core_integrate test_core_integrate.c)
# The machine catalog: override rules, and each machine's hold().
fs_unit_test(test_catalog test_catalog.c LIBS fs_catalog)
fs_unit_test(test_hold test_hold.c LIBS fs_catalog)
fs_unit_test(test_config_rtf test_config_rtf.c LIBS fs_config)
fs_unit_test(test_link_frames test_link_frames.c LIBS fs_catalog)
