# The web station in headless Chromium (tests/browser/station.test.mjs).
# gw_test_host comes from tests/gateway.
find_program(FS_NODE node)
find_program(FS_NPM npm)
# The station's set-point targets against a clamping model written in the
# test (node only, no browser, no packages).
if(FS_NODE)
  add_test(NAME station_setpoint_limits
           COMMAND ${FS_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/setpoint.test.mjs)
  set_tests_properties(station_setpoint_limits PROPERTIES LABELS "browser"
                       ENVIRONMENT "WEB_ROOT=${CMAKE_SOURCE_DIR}/clients/web" TIMEOUT 60)
endif()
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
