# Gateway tests: a test-only host (engine + gateway on a free loopback port)
# driven by Python's websockets (a WebSocket client that is not ours), and a
# libFuzzer run of the message parser.
if(NOT TARGET fs_gateway)
  return()
endif()

add_library(fs_test_cart STATIC test_cart.c)
target_link_libraries(fs_test_cart PUBLIC fs_core)
target_include_directories(fs_test_cart PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(gw_test_host gw_test_host.c)
target_link_libraries(gw_test_host PRIVATE fs_gateway fs_test_cart)

# Debian's python3 (where python3-websockets is installed), not whatever
# python3 comes first on PATH.
find_program(FS_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FS_DEBIAN_PYTHON)
  find_program(FS_DEBIAN_PYTHON python3 REQUIRED)
endif()
add_test(NAME gateway_protocol
         COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_protocol.py
                 --host $<TARGET_FILE:gw_test_host>)
# "unit": also run against the ASan+UBSan build of the host by `make test`.
set_tests_properties(gateway_protocol PROPERTIES LABELS "unit;gateway" TIMEOUT 180)
