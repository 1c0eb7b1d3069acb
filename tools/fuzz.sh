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
all=(world llm_response request image plan find_request perception_request spot_response)
if [ "$1" = --all ]; then targets=("${all[@]}"); else targets=("$1"); fi
for target in "${targets[@]}"; do
  if [[ ! " ${all[*]} " =~ " $target " ]]; then
    echo "fuzz.sh: unknown target \"$target\" (${all[*]})" >&2
    exit 2
  fi
done

# The targets are CMake targets (tests/fuzz/CMakeLists.txt) of a clang build of the project's own
# libraries, instrumented for libFuzzer, ASan and UBSan: no second list of sources to keep.
build_dir="${LOSAE_FUZZ_BUILD_DIR:-build-fuzz}"
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
echo "== building ${targets[*]} (clang, libFuzzer + ASan + UBSan, $build_dir/)"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLOSAE_FUZZ=ON -DLOSAE_BUILD_TESTS=OFF -DLOSAE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}" --target "${targets[@]/%/_fuzz}"

# The targets run side by side, LOSAE_JOBS at a time (each is one process on one core).
fuzz_one() {  # target seconds: runs it, prints its summary or its failure; exit status its own
  local target="$1" binary="$build_dir/tests/fuzz/$1_fuzz"
  mkdir -p "$out/$target"
  if "$binary" "$out/$target" "tests/fuzz/corpus/$target" -max_total_time="$2" -timeout=10 \
       -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$out/$target-crash-" \
       -print_final_stats=1 2>"$out/$target.log"; then
    echo "== $target: fuzzed for $2 s"
    grep -E "stat::number_of_executed_units|stat::new_units_added" "$out/$target.log" | sed 's/^/   /'
  else
    echo "fuzz.sh: $target failed; the input is in $out/$target-crash-*:" >&2
    tail -n 30 "$out/$target.log" >&2
    return 1
  fi
}
jobs="${LOSAE_JOBS:-2}"
status=0
running=0
for target in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || status=1
    running=$((running - 1))
  fi
  echo "== $target: fuzzing for $2 s"
  fuzz_one "$target" "$2" &
  running=$((running + 1))
done
while [ "$running" -gt 0 ]; do
  wait -n || status=1
  running=$((running - 1))
done
exit $status
