#!/usr/bin/env bash
# The main job. Sets up, builds, and runs what the system can do so far on the default farm:
# checks the world, starts the planning service, and plans a search route through it over gRPC.
# (Later issues make this the full FindObject demo: explore, reason, plan, walk, find, grasp.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

tools/setup-deps.sh
build_dir="${LOSAE_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${LOSAE_BUILD_TYPE:-RelWithDebInfo}" >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae losae-planning losae-health-probe

world="${LOSAE_WORLD:-tools/worlds/campus_farm.json}"
run_dir="${LOSAE_RUN_DIR:-run/demo}"
mkdir -p "$run_dir"
losae="$build_dir/tools/losae/losae"
probe="$build_dir/tools/health_probe/losae-health-probe"

echo
echo "== The farm"
"$losae" world check "$world"

port="${LOSAE_DEMO_PLANNING_PORT:-50054}"
"$build_dir/services/planning/losae-planning" --port "$port" --metrics_port -1 \
  >"$run_dir/planning.log" 2>&1 &
planning_pid=$!
trap 'kill "$planning_pid" 2>/dev/null || true; wait "$planning_pid" 2>/dev/null || true' EXIT
for _ in $(seq 1 50); do
  if "$probe" --addr "127.0.0.1:$port" --service losae.v1.PlanningService >/dev/null 2>&1; then
    break
  fi
  sleep 0.1
done
echo
echo "== losae-planning on 127.0.0.1:$port: $("$probe" --addr "127.0.0.1:$port")"

start=$(python3 -c 'import json,sys; t=json.load(open(sys.argv[1]))["trials"][0]; print(t["start"])' "$world")
echo
echo "== Search routes from $start, every seen label equally likely (no reasoning service yet)"
for objective in losae expected_distance; do
  echo
  "$losae" plan --world "$world" --uniform --start "$start" --objective "$objective" \
    --addr "127.0.0.1:$port"
done
echo
echo "planning log: $run_dir/planning.log"
