# Deployment: the Dockerfile, compose file and Kubernetes manifests are consistent (no container
# runtime needed); promtool validates Prometheus; the local stack runs with TLS, tokens and limits.
add_test(NAME deploy_static_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.py static
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(deploy_static_test PROPERTIES LABELS unit TIMEOUT 60)

add_test(NAME api_guard_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/api_guard.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(api_guard_test PROPERTIES LABELS unit TIMEOUT 120)

add_test(NAME prometheus_config_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/prometheus_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(prometheus_config_test PROPERTIES LABELS unit TIMEOUT 60)

add_test(NAME secure_stack_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/secure_stack_test.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR})
set_tests_properties(secure_stack_test PROPERTIES LABELS e2e TIMEOUT 300 COST 60)
