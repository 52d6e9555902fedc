cmake_minimum_required(VERSION 3.25)
project(fieldsim VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(FS_WERROR "Treat warnings as errors" ON)
set(FS_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")

add_compile_options(-Wall -Wextra -Wshadow -Wno-missing-field-initializers)
if(FS_WERROR)
  add_compile_options(-Werror)
endif()
# POSIX 2008 + XSI (clocks, threads, M_PI); the model library uses only M_PI.
add_compile_definitions(_XOPEN_SOURCE=700)
if(CMAKE_BUILD_TYPE STREQUAL "Release" OR CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  add_compile_options(-O2)
endif()
if(FS_SANITIZE)
  add_compile_options(-fsanitize=${FS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FS_SANITIZE})
endif()

find_package(PkgConfig REQUIRED)
enable_testing()
# Install layout and the build tree's staged data dir (before the targets).
include(cmake/install.cmake)

add_subdirectory(server)
add_subdirectory(clients)
add_subdirectory(tests)
include(cmake/install_targets.cmake)
