# Every client directory owns its CMakeLists.txt. Order: the shared client
# libraries first (wsc, rigkit), then the programs that link them.
add_subdirectory(wsc)
add_subdirectory(rigkit)
add_subdirectory(ctl)
add_subdirectory(controllers)
add_subdirectory(joystick)
add_subdirectory(latency)
add_subdirectory(soak)
