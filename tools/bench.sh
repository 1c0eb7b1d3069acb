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
  *) echo "bench.sh: unknown suite \"$suite\" (available: planning, reasoning, perception, orchestrator)" >&2; exit 2 ;;
esac
tools/setup-deps.sh >/dev/null
build_dir="${LOSAE_BENCH_BUILD_DIR:-build-bench}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLOSAE_BUILD_TESTS=OFF \
  -DLOSAE_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target "$target" losae-embeddings-convert
tools/prepare-data.sh "$build_dir"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
"$build_dir/tests/benchmarks/$target" "$@"
if [ "$suite" = reasoning ]; then
  cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target losae >/dev/null
  echo "== offline scorer on the trials (rank of the object each target was placed next to)"
  for world in tools/worlds/campus_farm.json tools/worlds/valley_market_garden.json; do
    "$build_dir/tools/losae/losae" score --world "$world" --trials | tail -n 1
  done
fi
