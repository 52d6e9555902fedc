# package.cmake — the Debian package (CPack DEB) and the systemd unit.
#   cmake -S . -B build/pkg -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr -DFS_TESTS=OFF
#   cmake --build build/pkg && (cd build/pkg && cpack -G DEB)
# makes three packages (the install components of cmake/install.cmake):
#   fieldsim        fieldsimd + fieldsimd.service, fieldsim-ctl, the rigs and
#                   controller examples, libfieldsim-client.so.0, the station,
#                   the default configs, the docs
#   fieldsim-tools  fieldsim-joy (SDL2) and fieldsim-model (MuJoCo)
#   fieldsim-dev    headers, libfieldsim-client.so, pkg-config and CMake
#                   package files, the examples' sources
# Runtime dependencies come from dpkg-shlibdeps.
configure_file(${CMAKE_SOURCE_DIR}/packaging/fieldsimd.service.in
               ${CMAKE_BINARY_DIR}/fieldsimd.service @ONLY)
# /lib/systemd/system for a /usr install (Debian 12 policy), else under the
# prefix (a unit there is only an example to copy).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(FS_SYSTEMD_UNITDIR /lib/systemd/system)
else()
  set(FS_SYSTEMD_UNITDIR ${CMAKE_INSTALL_LIBDIR}/systemd/system)
endif()
install(FILES ${CMAKE_BINARY_DIR}/fieldsimd.service DESTINATION ${FS_SYSTEMD_UNITDIR}
        COMPONENT runtime)

set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime tools dev)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME fieldsim)
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME fieldsim-tools)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME fieldsim-dev)
set(CPACK_DEBIAN_TOOLS_PACKAGE_DEPENDS "fieldsim (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "fieldsim (= ${PROJECT_VERSION}), cyclonedds-dev")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_PACKAGE_NAME fieldsim)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
# The maintainer of a package you build: set yours
# (-DFS_PACKAGE_CONTACT="Name <you@your.domain>"); the default is a
# placeholder, which lintian reports as bogus-mail-host.
set(FS_PACKAGE_CONTACT "fieldsim maintainers <fieldsim@localhost>"
    CACHE STRING "Maintainer of the Debian packages (Name <address>)")
set(CPACK_PACKAGE_CONTACT "${FS_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "networked simulation server for forestry and mining machines")
# (CPack takes the synopsis from the summary; this is the extended text.)
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "fieldsim simulates a forwarder crane and a mining shovel in real time\n"
    "and serves them over DDS and a WebSocket gateway with a browser\n"
    "joystick station. Includes libfieldsim-client for DDS controllers.")
string(REPLACE ";" "" CPACK_DEBIAN_PACKAGE_DESCRIPTION "${CPACK_DEBIAN_PACKAGE_DESCRIPTION}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# fieldsim-tools links libfieldsim-client from the fieldsim package (its
# Depends says so); dpkg-shlibdeps finds the library in the build tree.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_BINARY_DIR}/server/dds)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
# /etc/fieldsim/fieldsimd.json is the administrator's: kept on upgrade.
# The shared library: a shlibs entry for packages built against it, and
# ldconfig run by a dpkg trigger. Our own maintainer scripts (the systemd
# unit's daemon-reload, restart on upgrade, stop on removal) replace the ones
# CPack would write, which only call ldconfig (lintian:
# maintscript-calls-ldconfig).
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${CMAKE_BINARY_DIR}/debian/conffiles ${CMAKE_BINARY_DIR}/debian/shlibs
    ${CMAKE_BINARY_DIR}/debian/triggers ${CMAKE_SOURCE_DIR}/packaging/postinst
    ${CMAKE_SOURCE_DIR}/packaging/prerm ${CMAKE_SOURCE_DIR}/packaging/postrm)
file(WRITE ${CMAKE_BINARY_DIR}/debian/conffiles "/etc/fieldsim/fieldsimd.json\n")
file(WRITE ${CMAKE_BINARY_DIR}/debian/shlibs
     "libfieldsim-client ${PROJECT_VERSION_MAJOR} fieldsim (>= ${PROJECT_VERSION})\n")
file(WRITE ${CMAKE_BINARY_DIR}/debian/triggers "activate-noawait ldconfig\n")
# Debian wants a copyright file and a compressed changelog in each
# package's doc dir.
configure_file(${CMAKE_SOURCE_DIR}/packaging/changelog ${CMAKE_BINARY_DIR}/debian/changelog @ONLY)
execute_process(COMMAND gzip -9nf ${CMAKE_BINARY_DIR}/debian/changelog)
foreach(pair "runtime=fieldsim" "tools=fieldsim-tools" "dev=fieldsim-dev")
  string(REPLACE "=" ";" pair "${pair}")
  list(GET pair 0 _comp)
  list(GET pair 1 _pkg)
  install(FILES ${CMAKE_SOURCE_DIR}/packaging/copyright ${CMAKE_BINARY_DIR}/debian/changelog.gz
          DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${_pkg} COMPONENT ${_comp})
endforeach()
include(CPack)
