pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# fs_unit_test(NAME src... [LIBS lib...] [LABELS label...])  (links fs_core + LIBS)
# A cmocka test binary registered with ctest. Label "unit" marks the tests that
# `make test` runs a second time under AddressSanitizer + UBSan.
function(fs_unit_test name)
  cmake_parse_arguments(T "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} fs_core PkgConfig::CMOCKA m)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600)
endfunction()

# Every test directory owns its CMakeLists.txt.
foreach(dir unit engine forwarder forwarder_tools shovel dds gateway browser rigs record foxglove deploy training)
  add_subdirectory(${dir})
endforeach()

# The Python tests and tools stay pyflakes-clean (no unused names, no
# undefined ones): Debian's python3-pyflakes (scripts/install-deps.sh test).
find_program(FS_PYTHON3_DEBIAN python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(FS_PYTHON3_DEBIAN)
  add_test(NAME python_pyflakes
           COMMAND ${FS_PYTHON3_DEBIAN} -m pyflakes ${CMAKE_SOURCE_DIR}/tests
                   ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_SOURCE_DIR}/clients/python)
  set_tests_properties(python_pyflakes PROPERTIES LABELS "lint" TIMEOUT 120)
endif()
