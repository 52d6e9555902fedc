# The Foxglove WebSocket protocol of a real fieldsimd, checked by the
# independent client @foxglove/ws-protocol (node).
find_program(FS_NODE node)
find_program(FS_NPM npm)
if(FS_NODE AND FS_NPM AND TARGET fieldsimd)
  add_test(NAME foxglove_ws_client
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_CURRENT_BINARY_DIR}/node
                   $<TARGET_FILE:fieldsimd>)
  set_tests_properties(foxglove_ws_client PROPERTIES LABELS "node;gateway" TIMEOUT 300)
else()
  message(STATUS "foxglove_ws_client skipped: needs node, npm and fieldsimd")
endif()
