# Deployment tests: the installed tree, the package, containers, several hosts.
# Debian's python3 (python3-websockets), not a pyenv one.
find_program(FS_DEPLOY_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME deploy_install COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh
                                     ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(deploy_install PROPERTIES LABELS "deploy" TIMEOUT 300)

fs_unit_test(test_paths test_paths.c LIBS fs_paths)
target_compile_definitions(test_paths
                           PRIVATE FS_TEST_STAGED_DATADIR="${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/fieldsim")

# The Debian packages: built, the unit verified, installed with apt into a
# clean Debian 12 root and run there (root only; skipped otherwise).
add_test(NAME deploy_package COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_package.sh
                                     ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package)
set_tests_properties(deploy_package PROPERTIES LABELS "deploy" TIMEOUT 900 SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)

# Several hosts in network namespaces (root only; skipped otherwise).
if(TARGET fieldsimd AND TARGET fieldsim-shovel-cycle)
  add_test(NAME deploy_multihost
           COMMAND ${FS_DEPLOY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_multihost.py
                   --fieldsimd $<TARGET_FILE:fieldsimd>
                   --controller $<TARGET_FILE:fieldsim-shovel-cycle> --src ${CMAKE_SOURCE_DIR}
                   --version ${PROJECT_VERSION})
  set_tests_properties(deploy_multihost PROPERTIES LABELS "deploy" TIMEOUT 480 SKIP_RETURN_CODE 77)
endif()

# fieldsimd: --help/--version/getopt_long/exit codes, --print-config, SIGHUP.
add_test(NAME deploy_fieldsimd_cli
         COMMAND ${FS_DEPLOY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fieldsimd_cli.py
                 --fieldsimd $<TARGET_FILE:fieldsimd> --version ${PROJECT_VERSION})
set_tests_properties(deploy_fieldsimd_cli PROPERTIES LABELS "deploy" TIMEOUT 120)

# /metrics: Prometheus text format checked by an independent parser.
add_test(NAME deploy_metrics
         COMMAND ${FS_DEPLOY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_metrics.py
                 --fieldsimd $<TARGET_FILE:fieldsimd> --version ${PROJECT_VERSION})
set_tests_properties(deploy_metrics PROPERTIES LABELS "deploy" TIMEOUT 120)
fs_unit_test(test_late_counter test_late_counter.c LIBS fs_gateway)

# The container deployment (root and a Docker engine; skipped otherwise).
add_test(NAME deploy_container COMMAND ${FS_DEPLOY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_container.py)
set_tests_properties(deploy_container PROPERTIES LABELS "deploy;container" TIMEOUT 1500
                     SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# --help / --version / a bad option, the same in every program.
set(_progs fieldsimd fieldsim-ctl fieldsim-joy fieldsim-model fieldsim-latency fieldsim-soak
           fieldsim-forwarder-track fieldsim-shovel-cycle)
set(_files "")
foreach(p ${_progs})
  list(APPEND _files $<TARGET_FILE:${p}>)
endforeach()
add_test(NAME deploy_programs_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_programs_cli.sh
                                          ${PROJECT_VERSION} ${_files})
set_tests_properties(deploy_programs_cli PROPERTIES LABELS "deploy" TIMEOUT 120)
# "--opt=value" and "--opt value" give the same result, in every program.
add_test(NAME deploy_programs_optarg COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_programs_optarg.sh
                                             ${_files})
set_tests_properties(deploy_programs_optarg PROPERTIES LABELS "deploy" TIMEOUT 240)
# fieldsim-model: every verb's --help, usage errors and both spellings.
add_test(NAME deploy_model_verbs_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_model_verbs_cli.sh
                                             $<TARGET_FILE:fieldsim-model>)
set_tests_properties(deploy_model_verbs_cli PROPERTIES LABELS "deploy;cli" TIMEOUT 120)
# --log-level reaches Cyclone DDS's log categories and tracing (the info
# category in a network namespace of its own: root; that part skips otherwise).
add_test(NAME deploy_log_level
         COMMAND ${FS_DEPLOY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_log_level.py
                 --fieldsimd $<TARGET_FILE:fieldsimd> --src ${CMAKE_SOURCE_DIR})
set_tests_properties(deploy_log_level PROPERTIES LABELS "deploy" TIMEOUT 180)
