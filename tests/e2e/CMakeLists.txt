find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
losae_test(NAME orchestrator_e2e_test SOURCES orchestrator_e2e_test.cc LABEL e2e TIMEOUT 900
           DEPS losae::test_support losae::proto losae::world opencv_imgcodecs opencv_imgproc opencv_core)
target_include_directories(orchestrator_e2e_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(orchestrator_e2e_test PRIVATE
  LOSAE_SPOT_SIM="$<TARGET_FILE:losae-spot-sim>" LOSAE_PLANNING="$<TARGET_FILE:losae-planning>"
  LOSAE_REASONING="$<TARGET_FILE:losae-reasoning>" LOSAE_PERCEPTION="$<TARGET_FILE:losae-perception>"
  LOSAE_ORCHESTRATOR="$<TARGET_FILE:losae-orchestrator>" LOSAE_EVAL="$<TARGET_FILE:losae-eval>")
add_dependencies(orchestrator_e2e_test losae-spot-sim losae-planning losae-reasoning losae-perception
                 losae-orchestrator losae-eval)
# The longest test by far (a third of a pass under ASan): started first, so that the others run
# beside it instead of leaving it alone at the end (ctest orders by COST until it has measured).
# Its bound: 489 s under ASan + UBSan beside fleet_store_test on 003012f (2 cores), 900 s leaves
# a slower machine room.
set_tests_properties(orchestrator_e2e_test PROPERTIES COST 300)

# Two robots' orchestrators on one PostgreSQL memory, through tools/stack.sh. 230-259 s of ASan +
# UBSan alone on 2 cores, past 300 s on a loaded machine (the CI of 06ec219): 600 s leaves room.
add_test(NAME fleet_store_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_store_test.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR})
set_tests_properties(fleet_store_test PROPERTIES LABELS e2e TIMEOUT 600 COST 60)
