# Gateway tests: a test-only host (engine + gateway on a free loopback port)
# driven by Python's websockets (a WebSocket client that is not ours), and a
# libFuzzer run of the message parser.

add_library(fs_test_cart STATIC test_cart.c)
target_link_libraries(fs_test_cart PUBLIC fs_core)
target_include_directories(fs_test_cart PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

fs_unit_test(test_gw_parts test_gw_parts.c LIBS fs_gateway fs_test_cart LABELS unit gateway)
fs_unit_test(test_gw_backend test_gw_backend.c LIBS fs_gateway fs_test_cart LABELS unit gateway)
# "threaded" too: stopping the gateway while engine events arrive, under TSan.
fs_unit_test(test_gw_server test_gw_server.c LIBS fs_gateway fs_test_cart
             LABELS unit threaded gateway)
fs_unit_test(test_create_rule test_create_rule.c LIBS fs_gateway_proto fs_config
             LABELS unit gateway)

add_executable(gw_test_host gw_test_host.c heap_in_use.c)
target_link_libraries(gw_test_host PRIVATE fs_gateway fs_test_cart fs_dds_client)

# Debian's python3 (where python3-websockets is installed), not whatever
# python3 comes first on PATH.
# Benchmarks (run by bench_gateway.py; print figures, assert nothing).
pkg_check_modules(LWS REQUIRED IMPORTED_TARGET libwebsockets)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
find_package(Threads REQUIRED)
add_executable(gw_bench gw_bench.c)
target_link_libraries(gw_bench PRIVATE PkgConfig::LWS PkgConfig::JANSSON)
add_executable(lws_echo lws_echo.c)
target_link_libraries(lws_echo PRIVATE PkgConfig::LWS Threads::Threads)

find_program(FS_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FS_DEBIAN_PYTHON)
  find_program(FS_DEBIAN_PYTHON python3 REQUIRED)
endif()
add_test(NAME gateway_protocol
         COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_protocol.py
                 --host $<TARGET_FILE:gw_test_host>)
# "unit": also run against the ASan+UBSan build of the host by `make test`;
# "threaded": against the TSan build by `make test-tsan`.
set_tests_properties(gateway_protocol PROPERTIES LABELS "unit;threaded;gateway" TIMEOUT 300)
# Hostile clients: odd Origins, idle and guessing sockets, non-readers,
# malformed text; every request with an id answered once.
add_test(NAME gateway_abuse
         COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_abuse.py
                 --host $<TARGET_FILE:gw_test_host>)
set_tests_properties(gateway_abuse PROPERTIES LABELS "unit;threaded;gateway" TIMEOUT 300)

# libFuzzer on the message parser. Built with clang whatever the main
# compiler is; a bounded 30 s run is part of `make test` (label "fuzz"),
# `make fuzz` runs longer.
find_program(FS_CLANG NAMES clang clang-14)
if(FS_CLANG)
  set(_gw ${CMAKE_SOURCE_DIR}/server/gateway)
  set(_fuzz_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_proto.c ${_gw}/gw_proto.c ${_gw}/gw_fields.c
                ${_gw}/gw_error.c ${CMAKE_SOURCE_DIR}/server/engine/options.c
                ${CMAKE_CURRENT_SOURCE_DIR}/test_cart.c)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fuzz_proto
    COMMAND ${FS_CLANG} -std=c17 -g -O1 -D_XOPEN_SOURCE=700 -fsanitize=fuzzer,address,undefined
            -I${_gw} -I${CMAKE_SOURCE_DIR}/server/model -I${CMAKE_SOURCE_DIR}/server/engine
            -I${CMAKE_CURRENT_SOURCE_DIR}
            ${_fuzz_src} -ljansson -lm -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_proto
    DEPENDS ${_fuzz_src}
    COMMENT "Building the gateway parser fuzzer with clang")
  add_custom_target(fuzz_proto_bin ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/fuzz_proto)
  set(FS_FUZZ_SECONDS 30 CACHE STRING "Length of the fuzz run in ctest")
  add_test(NAME gateway_fuzz_proto
           COMMAND sh -c "mkdir -p corpus && exec ./fuzz_proto -max_total_time=${FS_FUZZ_SECONDS} -rss_limit_mb=1024 -max_len=4096 corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds"
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(gateway_fuzz_proto PROPERTIES LABELS "fuzz" TIMEOUT 900)

  # The dispatcher with sessions and leases (fuzz_dispatch.c): the gateway's
  # request path compiled with clang's coverage, over the unstarted engine,
  # catalog and record libraries of this build (not instrumented, so only in
  # a build without sanitizers: their runtimes would clash with clang's).
  if(NOT FS_SANITIZE)
    set(_fd_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_dispatch.c ${CMAKE_CURRENT_SOURCE_DIR}/test_cart.c)
    foreach(f dispatch session conn fanout sendq msg proto fields error config idmap async directory
              lifecycle backend_engine record metrics prom foxglove fox_frames fox_publish
              exercise instructor trace)
      list(APPEND _fd_src ${_gw}/gw_${f}.c)
    endforeach()
    set(_fd_libs fs_training_run fs_training fs_record fs_mcap fs_catalog fs_engine fs_instance_options fs_paths fs_forwarder
                 fs_shovel fs_core fs_thread)
    set(_fd_files "")
    foreach(l ${_fd_libs})
      list(APPEND _fd_files $<TARGET_FILE:${l}>)
    endforeach()
    add_custom_command(
      OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fuzz_dispatch
      COMMAND ${FS_CLANG} -std=c17 -g -O1 -D_XOPEN_SOURCE=700 -D_DEFAULT_SOURCE
              -fsanitize=fuzzer,address,undefined -I${_gw} -I${CMAKE_SOURCE_DIR}/server/model
              -I${CMAKE_SOURCE_DIR}/server/engine -I${CMAKE_SOURCE_DIR}/server/paths -I${CMAKE_BINARY_DIR}/server/paths
              -I${CMAKE_SOURCE_DIR}/server/thread
              -I${CMAKE_SOURCE_DIR}/server/record -I${CMAKE_SOURCE_DIR}/server/training
              -I${CMAKE_CURRENT_SOURCE_DIR} ${_fd_src}
              ${_fd_files} -lwebsockets -ljansson -lzstd -lz -ldl -lpthread -lm
              -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_dispatch
      DEPENDS ${_fd_src} ${_fd_libs}
      COMMENT "Building the gateway dispatcher fuzzer with clang")
    add_custom_target(fuzz_dispatch_bin ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/fuzz_dispatch)
    set(FS_FUZZ_DISPATCH_SECONDS 20 CACHE STRING "Length of the dispatcher fuzz run in ctest")
    add_test(NAME gateway_fuzz_dispatch
             COMMAND sh -c "mkdir -p corpus_dispatch && exec ./fuzz_dispatch -max_total_time=${FS_FUZZ_DISPATCH_SECONDS} -rss_limit_mb=2048 -max_len=4096 corpus_dispatch ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_dispatch_seeds"
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(gateway_fuzz_dispatch PROPERTIES LABELS "fuzz" TIMEOUT 900)
  endif()
endif()

# The DDS backend: fieldsimd --gateway-only driving a separate fieldsimd,
# and the gateway over a local engine and DDS at once (gw_test_host).
add_test(NAME gateway_dds
         COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_dds_gateway.py
                 --fieldsimd $<TARGET_FILE:fieldsimd> --host $<TARGET_FILE:gw_test_host>)
set_tests_properties(gateway_dds PROPERTIES LABELS "gateway;dds" TIMEOUT 120)

# The hold on every route of "the controller went away" (docs/protocol.md),
# against a real fieldsimd; the DDS case kills a DDS controller. In parts
# (test_safety.py PARTS, which checks this list) that run side by side, each
# with its own servers and timeout.
set(FS_SAFETY_PARTS close session lease lockstep ping dds)
string(REPLACE ";" "," FS_SAFETY_PARTS_CSV "${FS_SAFETY_PARTS}")
foreach(part IN LISTS FS_SAFETY_PARTS)
  add_test(NAME gateway_safety_${part}
           COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_safety.py
                   --fieldsimd $<TARGET_FILE:fieldsimd>
                   --track $<TARGET_FILE:fieldsim-forwarder-track>
                   --part ${part} --all-parts ${FS_SAFETY_PARTS_CSV})
  set_tests_properties(gateway_safety_${part} PROPERTIES LABELS "gateway;safety" TIMEOUT 900)
endforeach()

# fieldsimd --io-rt-priority: the gateway's service thread and the DDS
# publisher thread SCHED_FIFO (read back from /proc), nothing real-time by
# default; the scheduling half needs CAP_SYS_NICE and says so when skipped.
add_test(NAME gateway_io_priority
         COMMAND ${FS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_io_priority.py
                 --fieldsimd $<TARGET_FILE:fieldsimd>)
set_tests_properties(gateway_io_priority PROPERTIES LABELS "gateway;dds" TIMEOUT 120)
