# install_targets.cmake — the install rules that need the targets (included
# at the end of the top-level CMakeLists.txt; layout in cmake/install.cmake).
fs_install_programs(
  COMPONENT runtime fieldsimd fieldsim-ctl fieldsim-latency fieldsim-soak
  fieldsim-forwarder-track fieldsim-shovel-cycle)
fs_install_programs(COMPONENT tools fieldsim-joy fieldsim-model)

if(TARGET fs_dds_client)
  # libfieldsim-client.so, its headers and the two ways to find it.
  install(TARGETS fs_dds_client EXPORT fieldsimTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT dev)
  install(FILES ${FS_CLIENT_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fieldsim
          COMPONENT dev)
  # The complete IDL (base + generated machine types), for other DDS
  # implementations; staged in the build tree's data dir too.
  install(FILES ${FS_GENERATED_IDL} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fieldsim COMPONENT dev)
  install(FILES ${FS_GENERATED_IDL} DESTINATION ${CMAKE_INSTALL_DATADIR}/fieldsim/idl
          COMPONENT runtime)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/fieldsim/idl)
  if(NOT EXISTS ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/fieldsim/idl/fieldsim.idl)
    file(CREATE_LINK ${FS_GENERATED_IDL}
         ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/fieldsim/idl/fieldsim.idl SYMBOLIC)
  endif()
  set(_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/fieldsim)
  install(EXPORT fieldsimTargets NAMESPACE fieldsim:: DESTINATION ${_cmakedir} COMPONENT dev)
  configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/fieldsimConfig.cmake.in
                                ${CMAKE_BINARY_DIR}/fieldsimConfig.cmake INSTALL_DESTINATION ${_cmakedir})
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/fieldsimConfigVersion.cmake
                                   COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/fieldsimConfig.cmake ${CMAKE_BINARY_DIR}/fieldsimConfigVersion.cmake
          DESTINATION ${_cmakedir} COMPONENT dev)
  file(RELATIVE_PATH FS_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
  string(REGEX REPLACE "/$" "" FS_PC_TO_PREFIX "${FS_PC_TO_PREFIX}")
  configure_file(${CMAKE_SOURCE_DIR}/cmake/fieldsim-client.pc.in
                 ${CMAKE_BINARY_DIR}/fieldsim-client.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/fieldsim-client.pc
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
  # The controller examples as a project of their own (built out of tree).
  install(FILES ${CMAKE_SOURCE_DIR}/clients/controllers/forwarder_track.c
                ${CMAKE_SOURCE_DIR}/clients/controllers/shovel_cycle.c
                ${CMAKE_SOURCE_DIR}/clients/controllers/standalone/CMakeLists.txt
                ${CMAKE_SOURCE_DIR}/clients/controllers/standalone/Makefile
          DESTINATION ${CMAKE_INSTALL_DATADIR}/fieldsim/examples COMPONENT dev)
endif()
