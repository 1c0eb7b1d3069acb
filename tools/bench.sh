#!/usr/bin/env bash
# Benchmarks: tools/bench.sh planning [benchmark flags]. Builds Release with benchmarks into
# build-bench/ and runs the chosen suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
suite="${1:-planning}"
shift || true
case "$suite" in
  planning) target=planning_benchmark ;;
  *) echo "bench.sh: unknown suite \"$suite\" (available: planning)" >&2; exit 2 ;;
esac
tools/setup-deps.sh >/dev/null
build_dir="${LOSAE_BENCH_BUILD_DIR:-build-bench}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLOSAE_BUILD_TESTS=OFF \
  -DLOSAE_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target "$target"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
"$build_dir/tests/benchmarks/$target" "$@"
