# Deployment tests: the installed tree, the package, containers, several hosts.
if(TARGET fieldsimd AND TARGET fs_dds_client AND TARGET fieldsim-shovel-cycle)
  add_test(NAME deploy_install COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh
                                       ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(deploy_install PROPERTIES LABELS "deploy" TIMEOUT 300)
endif()

fs_unit_test(test_paths test_paths.c LIBS fs_paths)
target_compile_definitions(test_paths
                           PRIVATE FS_TEST_STAGED_DATADIR="${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/fieldsim")
