# Each part of the server is its own target, in dependency order. Every part
# is required: a missing directory or source file is a configure error.
add_subdirectory(model)
# Runtime file lookup (web root, configs, mappings), used by every part.
add_subdirectory(paths)
# Thread names and real-time priority of the gateway's and DDS adapter's threads.
add_subdirectory(thread)
add_subdirectory(engine)
add_subdirectory(record)
# Training exercises and scoring (pure, over model records), scripted runs.
add_subdirectory(training)
add_subdirectory(dds)
add_subdirectory(gateway)
# fieldsim-model: the offline command-line tool over the model library.
add_subdirectory(modeltool)
# fieldsimd itself (server/main.c): server/fieldsimd.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/fieldsimd.cmake)
