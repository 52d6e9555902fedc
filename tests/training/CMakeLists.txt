# Training: exercise files and scoring (server/training/).
fs_unit_test(test_exercise test_exercise.c LIBS fs_training fs_model)
target_compile_definitions(test_exercise PRIVATE FS_EXERCISE_DIR="${CMAKE_SOURCE_DIR}/exercises")
set_tests_properties(test_exercise PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
fs_unit_test(test_score test_score.c LIBS fs_training fs_model)
