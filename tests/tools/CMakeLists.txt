losae_test(NAME losae_cli_test SOURCES losae_cli_test.cc LABEL integration
           DEPS losae::test_support nlohmann_json::nlohmann_json)
target_compile_definitions(losae_cli_test PRIVATE LOSAE_CLI="$<TARGET_FILE:losae>"
                           LOSAE_HEALTH_PROBE="$<TARGET_FILE:losae-health-probe>"
                           LOSAE_PLANNING="$<TARGET_FILE:losae-planning>"
                           LOSAE_SPOT_SIM="$<TARGET_FILE:losae-spot-sim>"
                           LOSAE_CMAKE="${CMAKE_COMMAND}")
add_dependencies(losae_cli_test losae losae-health-probe losae-planning losae-spot-sim)

losae_test(NAME losae_live_line_test SOURCES live_line_test.cc LABEL unit DEPS losae::cli_live_line)

add_test(NAME generate_farms_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/generate_farms_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(generate_farms_test PROPERTIES LABELS unit TIMEOUT 300)

add_test(NAME look_probe_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/look_probe_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(look_probe_test PROPERTIES LABELS unit TIMEOUT 60)
