# The web station in headless Chromium (tests/browser/station.test.mjs).
# gw_test_host comes from tests/gateway.
find_program(FS_NODE node)
find_program(FS_NPM npm)
if(NOT FS_NODE OR NOT FS_NPM OR NOT EXISTS /usr/bin/chromium)
  message(STATUS "browser test skipped: needs node, npm and /usr/bin/chromium")
endif()
if(FS_NODE AND FS_NPM AND EXISTS /usr/bin/chromium)
  add_test(NAME browser_station
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:gw_test_host>
                   ${CMAKE_SOURCE_DIR}/clients/web ${CMAKE_CURRENT_BINARY_DIR}
                   ${CMAKE_SOURCE_DIR}/config)
  set_tests_properties(browser_station PROPERTIES LABELS "browser" TIMEOUT 420)
endif()
# The instructor view against a real fieldsimd (instructor.test.mjs).
if(FS_NODE AND FS_NPM AND EXISTS /usr/bin/chromium AND TARGET fieldsimd)
  add_test(NAME browser_instructor
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_instructor.sh $<TARGET_FILE:fieldsimd>
                   ${CMAKE_SOURCE_DIR}/clients/web ${CMAKE_CURRENT_BINARY_DIR}/instructor)
  set_tests_properties(browser_instructor PROPERTIES LABELS "browser;training" TIMEOUT 300)
endif()
