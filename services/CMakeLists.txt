# One folder per service: a pure core library, a thin gRPC adapter, main.cc.
add_subdirectory(planning)
add_subdirectory(reasoning)
add_subdirectory(spot_sim)
add_subdirectory(perception)
add_subdirectory(orchestrator)
add_subdirectory(fleet)
