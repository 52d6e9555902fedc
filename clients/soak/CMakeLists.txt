# fieldsim-soak: long-running load with faults (see soak.h). Its DDS
# controllers reuse the joystick station's DDS transport (fs_joy).
find_package(Threads REQUIRED)
add_executable(fieldsim-soak soak_main.c soak_actors.c soak_faults.c soak_series.c)
target_link_libraries(fieldsim-soak PRIVATE fs_rigkit fs_wsc fs_joy m)
