pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
find_package(mujoco REQUIRED)
# Debian's libmujoco-dev 2.2.2 exports /usr/include/libqhull_r/ as an include
# directory without shipping it; CMake refuses such targets, so drop the
# include directories that do not exist.
get_target_property(FS_MJ_INC mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
if(FS_MJ_INC)
  set(FS_MJ_INC_OK "")
  foreach(d ${FS_MJ_INC})
    if(EXISTS ${d})
      list(APPEND FS_MJ_INC_OK ${d})
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${FS_MJ_INC_OK}")
endif()

# Shared helpers of the machine verbs (URDF writer, MuJoCo harness, JSON
# helpers) as a library, so tests can link them without the CLI's main().
add_library(fs_modeltool_util STATIC urdf.c mujoco_bench.c json_util.c sim_util.c series_out.c
                                     forwarder_export.c fw_sizing.c)
target_include_directories(fs_modeltool_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_modeltool_util PUBLIC fs_model fs_catalog fs_record fs_rec_columns
                                               PkgConfig::JANSSON mujoco::mujoco m)

# Identification and spectra of recorded signals (shovel identify / spectrum):
# GSL least squares, FFTW transforms (Debian libgsl-dev, libfftw3-dev).
find_package(GSL REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
add_library(fs_ident STATIC ident.c)
target_include_directories(fs_ident PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_ident PUBLIC GSL::gsl PkgConfig::FFTW3 m)

# Named columns of a recorded run, from CSV or an MCAP recording.
add_library(fs_rec_columns STATIC rec_columns.c)
target_include_directories(fs_rec_columns PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_rec_columns PUBLIC fs_mcap PkgConfig::JANSSON m)

add_executable(fieldsim-model
  main.c
  cli_args.c
  forwarder_bench.c
  forwarder_bogie.c
  forwarder_cli.c
  forwarder_demo.c
  forwarder_id.c
  forwarder_profile.c
  forwarder_sim.c
  forwarder_urdf.c
  shovel_bench.c
  shovel_ident_cli.c
  shovel_cycle_cli.c
  shovel_cli.c
  shovel_id.c
  shovel_sim.c
  shovel_urdf.c
  replay_cli.c
  training_cli.c
  exercise_files.c)
target_link_libraries(fieldsim-model PRIVATE fs_modeltool_util fs_ident fs_rec_columns fs_model fs_record fs_training_run fs_paths PkgConfig::JANSSON)
