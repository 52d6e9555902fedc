# Each part of the server is its own target; a part that does not exist yet
# is skipped, so the tree builds at every commit.
add_subdirectory(model)
# Runtime file lookup (web root, configs, mappings), used by every part.
add_subdirectory(paths)
foreach(part engine record dds gateway)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
# fieldsim-model: the offline command-line tool over the model library.
add_subdirectory(modeltool)
# fieldsimd itself (server/main.c): server/fieldsimd.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/fieldsimd.cmake)
