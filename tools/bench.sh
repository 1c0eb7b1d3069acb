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
  # The default evaluation: offline on both farms with the offline scorer and with the fake LLM,
  # then 105 episodes on the simulated robot (campus farm: 15 trials × 7 methods).
  cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae-fake-llm losae-reasoning losae-planning \
    losae-perception losae-spot-sim losae-orchestrator losae-health-probe losae >/dev/null
  worlds=(--world tools/worlds/campus_farm.json --world tools/worlds/valley_market_garden.json)
  out="${LOSAE_EVAL_OUT:-run/eval}"
  mkdir -p "$out"
  echo "== offline, offline scorer: campus farm (15 trials × 10 starts × 7 methods)"
  started=$(date +%s.%N)
  "$build_dir/tools/eval/losae-eval" --world tools/worlds/campus_farm.json \
    --out "$out/offline-campus" "$@" >/dev/null 2>"$out/offline-campus.log" || { cat "$out/offline-campus.log"; exit 1; }
  echo "   $(awk -v a="$started" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}') s for $(head -n 1 "$out/offline-campus.log" | sed -E 's/.*: ([0-9]+) episodes.*/\1/') episodes (target < 60 s)"
  echo "== offline, offline scorer: both farms"
  "$build_dir/tools/eval/losae-eval" "${worlds[@]}" --out "$out/offline" "$@" 2>/dev/null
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
  echo "== sim: campus farm, every trial once, 7 methods, through the orchestrator and losae-spot-sim"
  # The planner as offline (losae-eval: exact up to 16 stops, else the heuristic for 10 ms), so the
  # two modes plan alike; the found-prior off, so episodes do not learn from the trials before them.
  # (Every flag reads LOSAE_<NAME>: these reach losae-planning and losae-orchestrator.)
  export LOSAE_BUILD_DIR="$build_dir" LOSAE_RUN_DIR="$out/stack" LOSAE_FOUND_PRIOR_WEIGHT=0 \
    LOSAE_EXACT_MAX_STOPS=16 LOSAE_PLAN_BUDGET_MS=10
  tools/stack.sh down >/dev/null 2>&1 || true
  tools/stack.sh up --world tools/worlds/campus_farm.json >/dev/null
  started=$(date +%s.%N)
  "$build_dir/tools/eval/losae-eval" --world tools/worlds/campus_farm.json --mode sim \
    --starts-per-trial 1 --out "$out/sim" "$@" 2>"$out/sim.log" || { tail -n 5 "$out/sim.log"; tools/stack.sh down; exit 1; }
  echo "   $(awk -v a="$started" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}') s for 105 episodes (target: 100 in < 10 min)"
  tools/stack.sh down >/dev/null
  exit 0
fi
"$build_dir/tests/benchmarks/$target" "$@"
if [ "$suite" = reasoning ]; then
  cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae >/dev/null
  echo "== offline scorer on the trials (rank of the object each target was placed next to)"
  for world in tools/worlds/campus_farm.json tools/worlds/valley_market_garden.json; do
    "$build_dir/tools/losae/losae" score --world "$world" --trials | tail -n 1
  done
fi
