# fs_engine: the simulation host (worker threads, pacing, time control,
# mailboxes, leases, publication). Knows models only through model.h.
# The rule for instance options from outside the process, alone (pure), so
# the gateway's message parser can use it without the engine.
add_library(fs_instance_options STATIC options.c)
target_include_directories(fs_instance_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_instance_options PUBLIC fs_model m)
set_target_properties(fs_instance_options PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(fs_engine STATIC engine.c fault.c hold.c mailbox.c params.c publish.c stats.c tap.c worker.c)
target_include_directories(fs_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
# Visible to the sibling parts (dds, gateway) that link pthread too.
set_target_properties(Threads::Threads PROPERTIES IMPORTED_GLOBAL TRUE)
target_link_libraries(fs_engine PUBLIC fs_instance_options fs_model Threads::Threads m)
set_target_properties(fs_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
