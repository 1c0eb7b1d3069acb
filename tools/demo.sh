#!/usr/bin/env bash
# The main job: set up, build, start the local stack (the five services on loopback, the simulated
# Spot on the farm), explore the farm, stage one of its trials, and find the target — reasoning,
# planning, walking, looking, walking up, grasping, bringing it back — then print the episode and
# draw it. Offline reasoning by default; with OPENAI_API_KEY set, the LLM.
#   LOSAE_WORLD (tools/worlds/campus_farm.json), LOSAE_DEMO_TRIAL (0), LOSAE_DEMO_METHOD (empty: the default search),
#   LOSAE_RUN_DIR (run/demo)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

tools/setup-deps.sh
build_dir="${LOSAE_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${LOSAE_BUILD_TYPE:-RelWithDebInfo}" >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae losae-planning losae-reasoning \
  losae-perception losae-spot-sim losae-orchestrator losae-health-probe losae-embeddings-convert
tools/prepare-data.sh "$build_dir"

world="${LOSAE_WORLD:-tools/worlds/campus_farm.json}"
trial="${LOSAE_DEMO_TRIAL:-0}"
method="${LOSAE_DEMO_METHOD:-}"
run_dir="${LOSAE_RUN_DIR:-run/demo}"
losae="$build_dir/tools/losae/losae"
export LOSAE_RUN_DIR="$run_dir" LOSAE_BUILD_DIR="$build_dir"

echo
echo "== The farm"
"$losae" world check "$world"
echo
echo "== The stack"
tools/stack.sh down >/dev/null 2>&1 || true
trap 'tools/stack.sh down >/dev/null 2>&1 || true' EXIT
tools/stack.sh up --world "$world"
"$losae" forget --all >/dev/null

echo
echo "== Exploring: every waypoint, a camera sweep all round, every tagged object remembered"
"$losae" explore
echo
"$losae" objects | tail -n 1

echo
echo "== Staging trial $trial of $(basename "$world")"
placed="$("$losae" sim place --world "$world" --trial "$trial")"
echo "$placed"
target="$(echo "$placed" | sed -E 's/^placed (.*) \(marker.*/\1/')"

echo
echo "== FindObject \"$target\" (${method:-the default search})"
"$losae" find "$target" ${method:+--method "$method"} | tee "$run_dir/episode.txt"
episode="$(awk '/^episode /{print $2; exit}' "$run_dir/episode.txt")"
"$losae" episode "$episode" --plot "$run_dir/episode.png" --world "$world" >/dev/null
echo
echo "picture of the episode: $run_dir/episode.png"
echo "logs, memory and episodes: $run_dir/ (losae episodes, losae episode $episode)"
