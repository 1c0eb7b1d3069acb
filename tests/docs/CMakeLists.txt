# Every shell block of the README and docs/: run as written (against a stack of its own) or, where
# it cannot run here, checked command by command and flag by flag (command_blocks_test.py says how).
add_test(NAME docs_commands_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/command_blocks_test.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(docs_commands_test PROPERTIES LABELS e2e TIMEOUT 900 COST 40)
