# The libFuzzer targets for the parsers of untrusted input, built from the project's own libraries
# (LOSAE_FUZZ=ON, clang); tools/fuzz.sh builds and runs them from the seed corpus in corpus/.
function(losae_fuzz_target name)
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_include_directories(${name}_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_fuzz PRIVATE ${ARGN})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
endfunction()

losae_fuzz_target(world losae::world)
losae_fuzz_target(llm_response losae::reasoning_core)
losae_fuzz_target(request losae::reasoning_core losae::page_token)
losae_fuzz_target(image losae::perception_core)
losae_fuzz_target(plan losae::planning_core)
losae_fuzz_target(find_request losae::find_request losae::proto)
losae_fuzz_target(perception_request losae::perception_requests losae::perception_core losae::proto)
losae_fuzz_target(spot_response losae::spot_client losae::spot_pose_proto losae::proto)
