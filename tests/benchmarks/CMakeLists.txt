# Performance targets are checked here (tools/bench.sh), not in timed tests.
losae_executable(NAME planning_benchmark SOURCES planning_benchmark.cc
                 DEPS losae::planning_core losae::planning_testing losae::eval_core losae::world
                      benchmark::benchmark)
target_compile_definitions(planning_benchmark PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
losae_executable(NAME reasoning_benchmark SOURCES reasoning_benchmark.cc
                 DEPS losae::reasoning_core losae::reasoning_dev_set losae::world losae::test_support
                      benchmark::benchmark
                      nlohmann_json::nlohmann_json)
target_compile_definitions(reasoning_benchmark PRIVATE
  LOSAE_FAKE_LLM="$<TARGET_FILE:losae-fake-llm>" LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reasoning_benchmark losae-fake-llm)
losae_executable(NAME perception_benchmark SOURCES perception_benchmark.cc
                 DEPS losae::perception_service losae::perception_scenes losae::pose_v1 benchmark::benchmark)
target_compile_definitions(perception_benchmark PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
losae_executable(NAME orchestrator_benchmark SOURCES orchestrator_benchmark.cc
                 DEPS losae::test_support losae::proto gRPC::grpc++)
target_compile_definitions(orchestrator_benchmark PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOSAE_SPOT_SIM="$<TARGET_FILE:losae-spot-sim>" LOSAE_PLANNING="$<TARGET_FILE:losae-planning>"
  LOSAE_REASONING="$<TARGET_FILE:losae-reasoning>" LOSAE_PERCEPTION="$<TARGET_FILE:losae-perception>"
  LOSAE_ORCHESTRATOR="$<TARGET_FILE:losae-orchestrator>")
add_dependencies(orchestrator_benchmark losae-spot-sim losae-planning losae-reasoning losae-perception
                 losae-orchestrator)
