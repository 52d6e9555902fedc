# fs_paths: runtime file lookup relative to the binary (fs_paths.h). Static
# and position-independent: linked into the programs and into
# libfieldsim-client.so, each copy finding the files from its own location.
include(GNUInstallDirs)
add_library(fs_paths STATIC fs_paths.c)
target_include_directories(fs_paths PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(fs_paths PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(fs_paths PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(
  fs_paths
  PRIVATE FS_INSTALL_DATADIR_REL="${CMAKE_INSTALL_DATADIR}"
          FS_INSTALL_FULL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}"
          FS_INSTALL_SYSCONFDIR_REL="${CMAKE_INSTALL_SYSCONFDIR}"
          FS_INSTALL_FULL_SYSCONFDIR="${CMAKE_INSTALL_FULL_SYSCONFDIR}")
# fs_version.h: the project version, for every program (linking fs_paths).
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/fs_version.h.in ${CMAKE_CURRENT_BINARY_DIR}/fs_version.h
               @ONLY)
target_include_directories(fs_paths PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
