# The controller examples built against an installed fieldsim
# (<prefix>/share/fieldsim/examples):
#   cmake -S <prefix>/share/fieldsim/examples -B build -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build
cmake_minimum_required(VERSION 3.25)
project(fieldsim_controllers LANGUAGES C)
set(CMAKE_C_STANDARD 17)
# M_PI and the POSIX clocks the examples use
add_compile_definitions(_XOPEN_SOURCE=700)
find_package(fieldsim 0 REQUIRED)
foreach(example forwarder_track shovel_cycle)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${example}.c)
    string(REPLACE "_" "-" name ${example})
    add_executable(${name} ${example}.c)
    target_link_libraries(${name} PRIVATE fieldsim::client m)
  endif()
endforeach()
