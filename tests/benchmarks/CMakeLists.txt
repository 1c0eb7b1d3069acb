# Performance targets are checked here (tools/bench.sh), not in timed tests.
losae_executable(NAME planning_benchmark SOURCES planning_benchmark.cc
                 DEPS losae::planning_core losae::planning_testing benchmark::benchmark)
losae_executable(NAME reasoning_benchmark SOURCES reasoning_benchmark.cc
                 DEPS losae::reasoning_core losae::world losae::test_support benchmark::benchmark
                      nlohmann_json::nlohmann_json)
target_compile_definitions(reasoning_benchmark PRIVATE
  LOSAE_FAKE_LLM="$<TARGET_FILE:losae-fake-llm>" LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reasoning_benchmark losae-fake-llm)
losae_executable(NAME perception_benchmark SOURCES perception_benchmark.cc
                 DEPS losae::perception_service losae::perception_scenes benchmark::benchmark)
target_compile_definitions(perception_benchmark PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
