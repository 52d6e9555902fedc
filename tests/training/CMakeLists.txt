# Training: exercise files and scoring (server/training/).
fs_unit_test(test_exercise test_exercise.c LIBS fs_training fs_model)
target_compile_definitions(test_exercise PRIVATE FS_EXERCISE_DIR="${CMAKE_SOURCE_DIR}/exercises")
set_tests_properties(test_exercise PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
fs_unit_test(test_score test_score.c LIBS fs_training fs_model)
# The live exercise service in process (engine, recorder, tee, scoring
# thread): "threaded" for TSan, "unit" for ASan+UBSan.
fs_unit_test(test_live test_live.c LIBS fs_training_run LABELS unit threaded training)
target_compile_definitions(test_live PRIVATE FS_EXERCISE_DIR="${CMAKE_SOURCE_DIR}/exercises")

# Scripted good and careless operators on every shipped exercise (an
# in-process engine each), live score = offline score of the recording.
find_program(FS_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FS_DEBIAN_PYTHON3)
  find_program(FS_DEBIAN_PYTHON3 python3 REQUIRED)
endif()
add_test(NAME training_exercise_runs
         COMMAND ${FS_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_exercise_runs.py
                 --model $<TARGET_FILE:fieldsim-model> --exercises ${CMAKE_SOURCE_DIR}/exercises)
set_tests_properties(training_exercise_runs PROPERTIES LABELS "training" TIMEOUT 600)

# Live exercises on a real fieldsimd: lease handover to a station, goal,
# time limit and stop ends, live score = offline score of the recording,
# admin only (test_live_exercise.py; Python websockets as the client).
if(TARGET fieldsimd AND TARGET fieldsim-ctl)
  add_test(NAME training_live_exercise
           COMMAND ${FS_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_live_exercise.py
                   --fieldsimd $<TARGET_FILE:fieldsimd> --model $<TARGET_FILE:fieldsim-model>
                   --ctl $<TARGET_FILE:fieldsim-ctl> --exercises ${CMAKE_SOURCE_DIR}/exercises)
  set_tests_properties(training_live_exercise PROPERTIES LABELS "training;gateway" TIMEOUT 300)
endif()

# The instructor's ops on a real fieldsimd: faults injected, heard by the
# station, recorded, replayed bit for bit and named in the report; freeze
# holds the machine and refuses resume/step; admin only.
if(TARGET fieldsimd)
  add_test(NAME training_instructor_ops
           COMMAND ${FS_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_instructor_ops.py
                   --fieldsimd $<TARGET_FILE:fieldsimd> --model $<TARGET_FILE:fieldsim-model>)
  set_tests_properties(training_instructor_ops PROPERTIES LABELS "training;gateway" TIMEOUT 300)
endif()
