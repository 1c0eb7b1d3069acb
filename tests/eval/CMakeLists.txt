losae_test(NAME evaluation_test SOURCES evaluation_test.cc LABEL integration TIMEOUT 300
           DEPS losae::eval_core losae::test_support)
target_compile_definitions(evaluation_test PRIVATE LOSAE_EVAL="$<TARGET_FILE:losae-eval>")
add_dependencies(evaluation_test losae-eval)
set_tests_properties(evaluation_test PROPERTIES COST 50)
