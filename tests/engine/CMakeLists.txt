# Engine tests: a toy model (damped oscillator with an event counter) drives
# the engine; the threaded ones also run under ThreadSanitizer (make test-tsan).
add_library(fs_toy_model STATIC toy_model.c)
target_link_libraries(fs_toy_model PUBLIC fs_core)
target_include_directories(fs_toy_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

fs_unit_test(test_engine_mailbox test_engine_mailbox.c LIBS fs_engine LABELS unit)
target_include_directories(test_engine_mailbox PRIVATE ${CMAKE_SOURCE_DIR}/server/engine)
foreach(t time commands lifecycle overload layout publish threads)
  fs_unit_test(test_engine_${t} test_engine_${t}.c LIBS fs_engine fs_toy_model LABELS unit threaded)
endforeach()
target_include_directories(test_engine_publish PRIVATE ${CMAKE_SOURCE_DIR}/server/engine)
target_include_directories(test_engine_threads PRIVATE ${CMAKE_SOURCE_DIR}/server/engine)

# fieldsim-bench-engine: capacity at 1 kHz, memory per instance, idle CPU.
# A benchmark, not a test (not registered with ctest): the toy model, the
# forwarder, the shovel or a mix.
add_executable(fieldsim-bench-engine bench_capacity.c)
target_link_libraries(fieldsim-bench-engine PRIVATE fs_engine fs_toy_model fs_model fs_record)
# --dds: the DDS server adapter as a listener (its write cost on the workers).
if(TARGET fs_dds)
  target_link_libraries(fieldsim-bench-engine PRIVATE fs_dds fs_dds_client)
  target_compile_definitions(fieldsim-bench-engine PRIVATE FS_BENCH_DDS)
endif()
