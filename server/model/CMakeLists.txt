# The model library: pure physics, no threads, no I/O, no allocation in step().
# One static library per part so a machine can be built and tested alone:
#   fs_core       small linear algebra, serial-chain Newton–Euler, integrators
#   fs_forwarder  the FERIC forwarder (links fs_core)
#   fs_shovel     the P&H 2300XPA shovel (links fs_core)
#   fs_model      everything (what the engine and the tools link)
add_library(fs_core STATIC core/chain.c core/integrate.c core/linalg.c)
target_include_directories(fs_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_core PUBLIC m)
set_target_properties(fs_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(forwarder)
add_subdirectory(shovel)

add_library(fs_model INTERFACE)
target_link_libraries(fs_model INTERFACE fs_core fs_forwarder fs_shovel)

# fs_catalog: the machine list and the JSON override rules (catalog.h), for
# every program that creates instances by machine name. Needs jansson, so it
# is its own library beside the pure model ones.
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
add_library(fs_catalog STATIC catalog.c)
target_include_directories(fs_catalog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_catalog PUBLIC fs_forwarder fs_shovel PkgConfig::JANSSON m)
set_target_properties(fs_catalog PROPERTIES POSITION_INDEPENDENT_CODE ON)
