# fs_thread: naming server threads and their real-time priority (fs_thread.h),
# for the gateway's and the DDS adapter's threads.
find_package(Threads REQUIRED)
add_library(fs_thread STATIC fs_thread.c)
target_include_directories(fs_thread PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(fs_thread PUBLIC Threads::Threads)
set_target_properties(fs_thread PROPERTIES POSITION_INDEPENDENT_CODE ON)
