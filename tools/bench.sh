#!/usr/bin/env bash
# Benchmarks: tools/bench.sh planning|reasoning|perception|orchestrator [flags]. Builds Release with benchmarks into
# build-bench/ and runs the chosen suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
suite="${1:-planning}"
shift || true
case "$suite" in
  planning) target=planning_benchmark ;;
  reasoning) target=reasoning_benchmark ;;
  perception) target=perception_benchmark ;;
  orchestrator) target=orchestrator_benchmark ;;
  eval) target=losae-eval ;;
  *) echo "bench.sh: unknown suite \"$suite\" (available: planning, reasoning, perception, orchestrator, eval)" >&2; exit 2 ;;
esac
tools/setup-deps.sh >/dev/null
build_dir="${LOSAE_BENCH_BUILD_DIR:-build-bench}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLOSAE_BUILD_TESTS=OFF \
  -DLOSAE_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target "$target" losae-embeddings-convert
tools/prepare-data.sh "$build_dir"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
if [ "$suite" = eval ]; then
  # The default evaluation: offline on the project's farms and on the generated ones with the
  # offline scorer, the project's with the fake LLM; then on the simulated robot: the campus farm
  # (every method), the valley and the generated farms (the default).
  cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae-fake-llm losae-reasoning losae-planning \
    losae-perception losae-spot-sim losae-orchestrator losae-health-probe losae >/dev/null
  worlds=(--world tools/worlds/campus_farm.json --world tools/worlds/valley_market_garden.json)
  generated=()
  for f in tools/worlds/generated/*.json; do generated+=(--world "$f"); done
  out="${LOSAE_EVAL_OUT:-run/eval}"
  mkdir -p "$out"
  summary() {  # the default's figures beside the references, from a results.json
    python3 - "$1" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["methods"]
d = m["default"]
line = f"   default: PE {d['pe_mean']:.2f}, SR {d['sr']:.2f}, SPL {d['spl']:.2f}"
if "uniform" in m:
    line += f"; uniform PE {m['uniform']['pe_mean']:.2f} (default − uniform {d['pe_mean'] - m['uniform']['pe_mean']:+.2f})"
if "mean_seconds" in d:
    line += f"; mean time {d['mean_seconds']:.0f} s"
if "first_pass_detection_rate" in d:
    line += f"; first-pass detection {d['first_pass_detection_rate']:.2f}"
if "worst_sim_offline_distance_ratio" in d:
    line += (f"; worst sim/offline distance {d['worst_sim_offline_distance_ratio']:.2f}, first plans"
             f" as offline {100 * d['first_plans_agree_with_offline']:.0f} %")
print(line)
PY
  }
  echo "== offline, offline scorer: campus farm (15 trials × 10 starts × every method)"
  started=$(date +%s.%N)
  "$build_dir/tools/eval/losae-eval" --world tools/worlds/campus_farm.json \
    --out "$out/offline-campus" "$@" >/dev/null 2>"$out/offline-campus.log" || { cat "$out/offline-campus.log"; exit 1; }
  echo "   $(awk -v a="$started" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}') s for $(head -n 1 "$out/offline-campus.log" | sed -E 's/.*: ([0-9]+) episodes.*/\1/') episodes (target < 60 s)"
  echo "== offline, offline scorer: the project's farms (targets: default PE >= 0.70, >= 0.15 above uniform)"
  "$build_dir/tools/eval/losae-eval" "${worlds[@]}" --out "$out/offline" "$@" 2>/dev/null | sed -n '/Table 2/,$p'
  summary "$out/offline/results.json"
  echo "== offline, offline scorer: $(( ${#generated[@]} / 2 )) generated farms of other shapes (tools/worlds/generated)"
  "$build_dir/tools/eval/losae-eval" "${generated[@]}" \
    --methods default,uniform,oracle,losae,expected_distance,hottest_object,hottest_waypoint,object_order,waypoint_order \
    --out "$out/offline-generated" "$@" 2>/dev/null | sed -n '/Table 2/,$p'
  summary "$out/offline-generated/results.json"
  echo "== offline, the fake LLM (losae-fake-llm's log-probabilities through losae-reasoning)"
  "$build_dir/tools/fake_llm/losae-fake-llm" --port 18181 >"$out/fake-llm.log" 2>&1 &
  fake=$!
  OPENAI_API_KEY=fake-key "$build_dir/services/reasoning/losae-reasoning" --port 50153 --metrics_port -1 \
    --llm_base_url http://127.0.0.1:18181/v1 --llm_max_in_flight 32 >"$out/reasoning-fake.log" 2>&1 &
  reasoning=$!
  trap 'kill $fake $reasoning 2>/dev/null || true' EXIT
  for _ in $(seq 1 100); do
    "$build_dir/tools/health_probe/losae-health-probe" --addr 127.0.0.1:50153 >/dev/null 2>&1 && break; sleep 0.1
  done
  "$build_dir/tools/eval/losae-eval" "${worlds[@]}" --backend fake \
    --reasoning-addr 127.0.0.1:50153 --out "$out/offline-fake" "$@" 2>/dev/null
  kill $fake $reasoning 2>/dev/null || true
  # Sim: through the orchestrator and losae-spot-sim, one stack per farm (perception's label map is
  # the farm's). The planner as offline (exact up to 16 stops, else the heuristic for 10 ms), so the
  # two modes plan alike; losae-eval turns the found prior off per episode. The simulator moves
  # instantly here, so its clock measures this computer, not a robot: the orchestrator prices by the
  # documented time model instead of learning that walks are free (README, the time model).
  export LOSAE_BUILD_DIR="$build_dir" LOSAE_RUN_DIR="$out/stack" LOSAE_EXACT_MAX_STOPS=16 LOSAE_PLAN_BUDGET_MS=10
  export LOSAE_ORCHESTRATOR_FLAGS="${LOSAE_ORCHESTRATOR_FLAGS:---learn_times=false}"
  # The stack's ports move with LOSAE_STACK_PORT_OFFSET (a bench beside a developer's stack).
  stack_offset="${LOSAE_STACK_PORT_OFFSET:-0}"
  sim_eval() {  # world, out name, losae-eval flags...
    local world="$1" name="$2"
    shift 2
    tools/stack.sh down >/dev/null 2>&1 || true
    rm -rf "$LOSAE_RUN_DIR"
    tools/stack.sh up --world "$world" >/dev/null
    local started
    started=$(date +%s.%N)
    "$build_dir/tools/eval/losae-eval" --world "$world" --mode sim --out "$out/$name" \
      --orchestrator-addr "127.0.0.1:$((50051 + stack_offset))" --sim-addr "127.0.0.1:$((50060 + stack_offset))" "$@" \
      2>"$out/$name.log" | sed -n '/Table 1/,/Table 2/p' | head -n -1 || { tail -n 5 "$out/$name.log"; tools/stack.sh down; exit 1; }
    echo "   $(awk -v a="$started" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}') s (target: 100 episodes in < 10 min)"
    summary "$out/$name/results.json"
    tools/stack.sh down >/dev/null
  }
  echo "== sim: campus farm, every trial once, every method (targets: default SR >= 0.95, SPL >= 0.65, first-pass detection >= 0.98)"
  sim_eval tools/worlds/campus_farm.json sim --starts-per-trial 1 "$@"
  echo "== sim: campus farm, the default from 3 starts per trial"
  sim_eval tools/worlds/campus_farm.json sim-campus-default --methods default --starts-per-trial 3 "$@"
  echo "== sim: valley market garden, the default from 2 starts per trial"
  sim_eval tools/worlds/valley_market_garden.json sim-valley --methods default --starts-per-trial 2 "$@"
  for f in tools/worlds/generated/*_1.json; do
    echo "== sim: $(basename "$f" .json), the default from 2 starts per trial"
    sim_eval "$f" "sim-$(basename "$f" .json)" --methods default --starts-per-trial 2 "$@"
  done
  exit 0
fi
"$build_dir/tests/benchmarks/$target" "$@"
if [ "$suite" = reasoning ]; then
  cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae >/dev/null
  echo "== offline scorer on the trials, held out (rank of the object each target was placed next to)"
  for world in tools/worlds/campus_farm.json tools/worlds/valley_market_garden.json \
    tools/worlds/generated/*.json; do
    "$build_dir/tools/losae/losae" score --world "$world" --trials --json
  done | python3 -c '
import json, sys
decoder, text, at, rows = json.JSONDecoder(), sys.stdin.read(), 0, []
while at < len(text.strip()):
    row, end = decoder.raw_decode(text, at)
    rows.append(row)
    at = end + (len(text[end:]) - len(text[end:].lstrip()))
for r in rows:
    print("  %-22s %2d labels: top-1 %2d/%2d, top-3 %2d/%2d" % (r["world"], r["labels"], r["top1"], r["count"], r["top3"], r["count"]))
n = sum(r["count"] for r in rows)
print("  all %d trials: top-1 %.2f, top-3 %.2f" % (n, sum(r["top1"] for r in rows) / n, sum(r["top3"] for r in rows) / n))
'

fi
