# Performance targets are checked here (tools/bench.sh), not in timed tests.
losae_executable(NAME planning_benchmark SOURCES planning_benchmark.cc
                 DEPS losae::planning_core losae::planning_testing benchmark::benchmark)
