# install.cmake — where fieldsim goes on `cmake --install` (GNUInstallDirs),
# and the same data layout staged in the build tree so that binaries find
# their runtime files the same way in both (server/paths/fs_paths.h):
#
#   bin/                      fieldsimd, fieldsim-ctl, -joy, -model, the rigs,
#                             the controller examples
#   lib/<multiarch>/          libfieldsim-client.so, its pkg-config file and
#                             CMake package (find_package(fieldsim))
#   include/fieldsim/         the client headers
#   share/fieldsim/web/       the browser station
#   share/fieldsim/config/    the shipped default configs (cyclonedds*.xml, ...)
#   share/fieldsim/idl/       fieldsim.idl (generated: base + machine types)
#   share/fieldsim/exercises/ the training exercises (docs/training.md)
#   share/fieldsim/examples/  the controller examples' sources and an
#                             out-of-tree CMakeLists.txt
#   share/doc/fieldsim/       README and docs/
#   etc/fieldsim/             fieldsimd.json, the administrator's copy
#                             (/etc/fieldsim for a /usr install)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# What the shipped data dir holds, by source location.
# (The IDL is generated: installed from the build by install_targets.cmake.)
set(FS_DATA_DIRS "web=clients/web" "config=config" "exercises=exercises")

# Build-tree staging: <build>/share/fieldsim/<name> -> the sources.
set(_stage ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/fieldsim)
file(MAKE_DIRECTORY ${_stage})
foreach(pair ${FS_DATA_DIRS})
  string(REPLACE "=" ";" pair "${pair}")
  list(GET pair 0 _name)
  list(GET pair 1 _src)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${_src} AND NOT EXISTS ${_stage}/${_name})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${_src} ${_stage}/${_name} SYMBOLIC)
  endif()
  if(EXISTS ${CMAKE_SOURCE_DIR}/${_src})
    install(DIRECTORY ${CMAKE_SOURCE_DIR}/${_src}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fieldsim/${_name}
            COMPONENT runtime)
  endif()
endforeach()

# Installed binaries find libfieldsim-client.so next to their prefix, also in
# a relocated prefix; a /usr install (the Debian package) needs no RPATH.
file(RELATIVE_PATH _bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(CMAKE_INSTALL_RPATH "$ORIGIN/${_bin_to_lib}")
endif()

# The administrator's config (kept on upgrade by the package: a conffile).
# A /usr install puts it in /etc (GNUInstallDirs' FULL_SYSCONFDIR); any other
# prefix in <prefix>/etc, relative, so `cmake --install --prefix` moves it.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(FS_INSTALL_CONFDIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/fieldsim)
else()
  set(FS_INSTALL_CONFDIR ${CMAKE_INSTALL_SYSCONFDIR}/fieldsim)
endif()
install(FILES ${CMAKE_SOURCE_DIR}/config/fieldsimd.json DESTINATION ${FS_INSTALL_CONFDIR}
        COMPONENT runtime)

install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs
        COMPONENT runtime)

# fs_install_programs(COMPONENT c target...): the programs that exist in
# this build. Components (one Debian package each, packaging/package.cmake):
#   runtime  the server, the DDS tools and rigs, the library, station, configs
#   tools    the programs with heavy desktop dependencies (SDL2, MuJoCo)
#   dev      headers, pkg-config, CMake package, the examples' sources
function(fs_install_programs)
  cmake_parse_arguments(P "" "COMPONENT" "" ${ARGN})
  foreach(t ${P_UNPARSED_ARGUMENTS})
    if(TARGET ${t})
      set_target_properties(${t} PROPERTIES INSTALL_RPATH "${CMAKE_INSTALL_RPATH}")
      install(TARGETS ${t} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${P_COMPONENT})
    endif()
  endforeach()
endfunction()
