#!/usr/bin/env bash
# The main job. Sets up, builds, and runs what the system can do so far on the default farm:
# starts the reasoning and planning services, asks where a trial's target probably is, plans the
# search route, and shows at which stop the route would find it. (Later issues make this the full
# FindObject demo on the simulated Spot: explore, reason, plan, walk, detect, grasp, return.)
# With OPENAI_API_KEY set, reasoning uses the LLM; without it, the offline scorer.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

tools/setup-deps.sh
build_dir="${LOSAE_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${LOSAE_BUILD_TYPE:-RelWithDebInfo}" >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae losae-planning losae-reasoning \
  losae-health-probe losae-embeddings-convert
tools/prepare-data.sh "$build_dir"

world="${LOSAE_WORLD:-tools/worlds/campus_farm.json}"
trial="${LOSAE_DEMO_TRIAL:-0}"
run_dir="${LOSAE_RUN_DIR:-run/demo}"
mkdir -p "$run_dir"
losae="$build_dir/tools/losae/losae"
probe="$build_dir/tools/health_probe/losae-health-probe"
planning_port="${LOSAE_DEMO_PLANNING_PORT:-50054}"
reasoning_port="${LOSAE_DEMO_REASONING_PORT:-50053}"

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
wait_healthy() {  # address service log
  for _ in $(seq 1 100); do
    if "$probe" --addr "$1" --service "$2" >/dev/null 2>&1; then return 0; fi
    sleep 0.1
  done
  echo "demo: $2 at $1 did not become healthy; see $3" >&2
  exit 1
}

echo
echo "== The farm"
"$losae" world check "$world"

"$build_dir/services/planning/losae-planning" --port "$planning_port" --metrics_port -1 \
  >"$run_dir/planning.log" 2>&1 &
pids+=($!)
"$build_dir/services/reasoning/losae-reasoning" --port "$reasoning_port" --metrics_port -1 \
  --cache_path "$run_dir/reasoning-cache.sqlite" >"$run_dir/reasoning.log" 2>&1 &
pids+=($!)
wait_healthy "127.0.0.1:$planning_port" losae.v1.PlanningService "$run_dir/planning.log"
wait_healthy "127.0.0.1:$reasoning_port" losae.v1.ReasoningService "$run_dir/reasoning.log"
echo
echo "== Services: planning $("$probe" --addr "127.0.0.1:$planning_port" | cut -d' ' -f3)," \
  "reasoning $("$probe" --addr "127.0.0.1:$reasoning_port" | cut -d' ' -f3)"

read -r target start target_waypoint seen < <(python3 - "$world" "$trial" <<'PY'
import json, sys
w = json.load(open(sys.argv[1])); t = w["trials"][int(sys.argv[2])]
start = t["start"] if t["start"] != "random" else w["waypoints"][0]["id"]
labels = sorted({o["label"] for o in w["objects"]})
print(t["target"].replace(" ", "_"), start, t["target_waypoint"], ",".join(labels).replace(" ", "_"))
PY
)
target="${target//_/ }"
seen="${seen//_/ }"
echo
echo "== Where would a worker's \"$target\" be? (reasoning over every label the robot has seen)"
"$losae" score --target "$target" --seen "$seen" --addr "127.0.0.1:$reasoning_port" | head -n 9
"$losae" score --target "$target" --seen "$seen" --addr "127.0.0.1:$reasoning_port" --json \
  >"$run_dir/scores.json"

for objective in losae expected_distance; do
  echo
  echo "== Search route from $start ($objective)"
  "$losae" plan --world "$world" --scores "$run_dir/scores.json" --start "$start" \
    --objective "$objective" --addr "127.0.0.1:$planning_port" | head -n 12
  "$losae" plan --world "$world" --scores "$run_dir/scores.json" --start "$start" \
    --objective "$objective" --addr "127.0.0.1:$planning_port" --json >"$run_dir/plan-$objective.json"
  python3 - "$run_dir/plan-$objective.json" "$world" "$start" "$target_waypoint" "$target" <<'PY'
import heapq, json, math, sys
plan = json.load(open(sys.argv[1])); world = json.load(open(sys.argv[2]))
start, where, target = sys.argv[3], sys.argv[4], sys.argv[5]
pos = {w["id"]: (w["x"], w["y"]) for w in world["waypoints"]}
adj = {w: [] for w in pos}
for e in world["edges"]:
    length = e.get("length", math.dist(pos[e["from"]], pos[e["to"]]))
    adj[e["from"]].append((e["to"], length)); adj[e["to"]].append((e["from"], length))
dist, queue = {start: 0.0}, [(0.0, start)]
while queue:
    d, node = heapq.heappop(queue)
    if d > dist[node]: continue
    for nxt, length in adj[node]:
        if d + length < dist.get(nxt, math.inf):
            dist[nxt] = d + length; heapq.heappush(queue, (d + length, nxt))
for i, stop in enumerate(plan["stops"]):
    if stop["waypoint_id"] == where:
        walked = stop["cumulative_distance"]
        pe = dist[where] / walked if walked > 0 else 1.0
        print(f"   -> the {target} is at {where}: found at stop {i + 1} of {len(plan['stops'])} after "
              f"{walked:.1f} m; the shortest path is {dist[where]:.1f} m (path efficiency {pe:.2f})")
        break
else:
    print(f"   -> the {target} is at {where}, which holds no seen object: the route never stops there")
PY
done
echo
echo "logs and outputs: $run_dir/"
