#!/usr/bin/env bash
# libFuzzer targets for the parsers of untrusted input (tests/fuzz/*_fuzz.cc), built with Debian's
# clang under AddressSanitizer + UndefinedBehaviorSanitizer.
#
#   tools/fuzz.sh --all SECONDS      build every target and run each for SECONDS
#   tools/fuzz.sh TARGET SECONDS     one target (world, llm_response, request, image, plan,
#                                    find_request, perception_request, spot_response)
#
# Each run starts from the committed seed corpus (tests/fuzz/corpus/TARGET) and writes what it
# finds to run/fuzz/TARGET; a crash, leak or timeout exits non-zero and leaves the input in
# run/fuzz/TARGET-crash-*, to be turned into a regression test.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
if [ $# -ne 2 ] || ! [[ "$2" =~ ^[0-9]+$ ]]; then
  echo "usage: tools/fuzz.sh --all SECONDS | tools/fuzz.sh TARGET SECONDS" >&2
  exit 2
fi
cxx="${LOSAE_FUZZ_CXX:-clang++}"
if ! command -v "$cxx" >/dev/null 2>&1; then
  echo "fuzz.sh: $cxx not found (tools/setup-deps.sh installs Debian's clang)" >&2
  exit 1
fi
out="${LOSAE_FUZZ_DIR:-run/fuzz}"
mkdir -p "$out"

# The planner and its graph, for the targets that reach it.
planner_sources="services/planning/core/instance.cc services/planning/core/solver.cc services/planning/core/objective.cc services/planning/core/planner.cc common/world/graph.cc"
# Each target and the project sources it needs (no servers, no network; spot_response links gRPC
# only for grpc::Status).
declare -A sources=(
  [world]="common/world/world.cc common/world/graph.cc"
  [llm_response]="services/reasoning/core/openai_scorer.cc services/reasoning/core/embeddings.cc services/reasoning/core/label_text.cc services/reasoning/core/scorer.cc services/reasoning/core/retry.cc"
  [request]="services/reasoning/core/request_validation.cc services/reasoning/core/label_text.cc services/orchestrator/core/page_token.cc"
  [image]="services/perception/core/image_io.cc services/perception/core/types.cc"
  [plan]="$planner_sources"
  [find_request]="services/orchestrator/service/find_request.cc services/reasoning/core/label_text.cc common/search/search_policy.cc common/search/look_plan.cc $planner_sources"
  [perception_request]="services/perception/service/perception_requests.cc services/perception/core/aruco_detector.cc services/perception/core/image_io.cc services/perception/core/types.cc services/perception/core/localization.cc services/perception/core/segmentation.cc services/perception/core/grasp.cc common/geometry/pose_v1.cc common/geometry/se3.cc"
  [spot_response]="common/spot_client/responses.cc common/spot_client/pose_proto.cc common/spot_client/robot_error.cc common/spot_client/spot_errors.cc common/geometry/se3.cc common/runtime/grpc_status.cc"
)
# The schema a target reads (messages only, generated here with protoc and built with the same
# flags; no gRPC stubs).
losae_protos="losae/v1/types.proto losae/v1/perception.proto losae/v1/planning.proto losae/v1/reasoning.proto losae/v1/orchestrator.proto"
spot_protos="bosdyn/api/header.proto bosdyn/api/geometry.proto bosdyn/api/lease.proto bosdyn/api/robot_state.proto bosdyn/api/image.proto bosdyn/api/trajectory.proto bosdyn/api/robot_command.proto bosdyn/api/power.proto bosdyn/api/manipulation_api.proto bosdyn/api/graph_nav/graph_nav.proto"
declare -A protos=([find_request]="$losae_protos" [perception_request]="losae/v1/types.proto losae/v1/perception.proto"
                   [spot_response]="$spot_protos")
# Libraries beyond Abseil, per target.
declare -A libraries=([image]="$(pkg-config --cflags --libs opencv4)"
                      [find_request]="$(pkg-config --libs protobuf)"
                      [perception_request]="$(pkg-config --cflags --libs opencv4 eigen3 protobuf)"
                      [spot_response]="$(pkg-config --cflags --libs protobuf grpc++)")
if [ "$1" = --all ]; then targets=(world llm_response request image plan find_request perception_request spot_response); else targets=("$1"); fi
for target in "${targets[@]}"; do
  if [ -z "${sources[$target]:-}" ]; then
    echo "fuzz.sh: unknown target \"$target\" (world, llm_response, request, image, plan, find_request, perception_request, spot_response)" >&2
    exit 2
  fi
done

absl_libs="$(pkg-config --libs absl_status absl_statusor absl_strings absl_str_format absl_time absl_flat_hash_map)"
flags=(-std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
       -fno-sanitize-recover=undefined -I"$root")
# Generated message code, compiled once per .proto (kept while the .proto is older than it).
generated="$out/gen"
proto_objects() {  # .proto paths under proto/ → object files, printed
  local file object
  for file in "$@"; do
    object="$generated/${file%.proto}.pb.o"
    if [ ! -f "$object" ] || [ "proto/$file" -nt "$object" ]; then
      mkdir -p "$generated"
      protoc -I proto --cpp_out="$generated" "proto/$file"
      "$cxx" "${flags[@]/-fsanitize=fuzzer,/-fsanitize=fuzzer-no-link,}" -w -I"$generated" -c \
        "$generated/${file%.proto}.pb.cc" -o "$object"
    fi
    echo "$object"
  done
}

status=0
for target in "${targets[@]}"; do
  binary="$out/${target}_fuzz"
  echo "== $target: building"
  objects=()
  if [ -n "${protos[$target]:-}" ]; then
    # shellcheck disable=SC2086
    mapfile -t objects < <(proto_objects ${protos[$target]})
  fi
  # shellcheck disable=SC2086
  "$cxx" "${flags[@]}" -I"$generated" "tests/fuzz/${target}_fuzz.cc" ${sources[$target]} \
    "${objects[@]}" -o "$binary" ${libraries[$target]:-} $absl_libs
  mkdir -p "$out/$target"
  echo "== $target: fuzzing for $2 s"
  if "$binary" "$out/$target" "tests/fuzz/corpus/$target" -max_total_time="$2" -timeout=10 \
       -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$out/$target-crash-" \
       -print_final_stats=1 2>"$out/$target.log"; then
    grep -E "stat::number_of_executed_units|stat::new_units_added" "$out/$target.log" | sed 's/^/   /'
  else
    status=1
    echo "fuzz.sh: $target failed; the input is in $out/$target-crash-*:" >&2
    tail -n 30 "$out/$target.log" >&2
  fi
done
exit $status
