# fs_training: exercise files (exercise.h) and scoring (score.h) — pure
# functions over model records; jansson for the exercise files only.
if(NOT TARGET PkgConfig::JANSSON)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
endif()
add_library(fs_training STATIC exercise.c fieldref.c score.c)
target_include_directories(fs_training PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_training PUBLIC fs_catalog PkgConfig::JANSSON m)
set_target_properties(fs_training PROPERTIES POSITION_INDEPENDENT_CODE ON)

# fs_training_run: scripted operators, offline scoring of recordings and
# in-process runs (needs the engine and the recorder).
# live.c: exercises on a running engine, scored from the recorder's tee.
add_library(fs_training_run STATIC operator.c run.c report.c live.c)
target_include_directories(fs_training_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_training_run PUBLIC fs_training fs_record fs_engine fs_model)
