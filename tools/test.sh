#!/usr/bin/env bash
# The project's test command: set-up, configure (Ninja, ccache), build, run every test (all labels);
# then the whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/), and
# the concurrency-heavy tests under ThreadSanitizer (build-tsan/).
#   tools/test.sh [--fast] [ctest arguments, e.g. -L unit]
# --fast runs the first pass only (the edit-build loop); ctest arguments apply to every pass.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
fast=0
if [ "${1:-}" = --fast ]; then
  fast=1
  shift
fi

tools/setup-deps.sh

build_dir="${LOSAE_BUILD_DIR:-build}"
case "$build_dir" in /*) ;; *) build_dir="$root/$build_dir" ;; esac
jobs="${LOSAE_JOBS:-2}"
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
# Paths relative to the checkout, so another clone of the same commit hits the same cache entries.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"

# The benchmarks are built too (not run: tools/bench.sh does that), so that they keep compiling.
cmake -S . -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE="${LOSAE_BUILD_TYPE:-RelWithDebInfo}" \
  -DLOSAE_BUILD_TESTS=ON -DLOSAE_BUILD_BENCHMARKS=ON
cmake --build "$build_dir" -j "$jobs"
tools/prepare-data.sh "$build_dir"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
[ "$fast" = 1 ] && exit 0

# The concurrency-heavy tests: the Spot client against the simulator, the simulator, the episode
# runner and the orchestrator's service (one episode at a time), the stores, reasoning's LLM
# transport and cache, and a fleet search (a thread per robot's part).
tsan_tests=(spot_client_sim_test sim_robot_test orchestrator_episode_runner_test
            orchestrator_service_test orchestrator_memory_store_test llm_client_test
            fleet_search_test)
sanitized() {  # name, sanitizers, targets (all when empty), ctest arguments...
  local name="$1" sanitize="$2" targets="$3"
  shift 3
  local dir="${build_dir}-${name}" started
  started=$(date +%s)
  echo "== $name: building ($sanitize)"
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOSAE_BUILD_TESTS=ON \
    -DLOSAE_SANITIZE="$sanitize" >/dev/null
  # shellcheck disable=SC2086
  cmake --build "$dir" -j "$jobs" ${targets:+--target $targets}
  echo "== $name: testing"
  # Reports go to files too: a service a test started reports there, not on the test's output.
  rm -rf "$dir/sanitizer-reports"
  mkdir -p "$dir/sanitizer-reports"
  # Each test runs once: sanitized code runs 2-5 times slower, and the tests' time bounds widen
  # under a sanitizer (tests/testing/timing.h) instead of a failure being retried.
  if ! ctest --test-dir "$dir" --output-on-failure -j "$jobs" "$@"; then
    for report in "$dir"/sanitizer-reports/*; do
      [ -s "$report" ] && { echo "-- $report"; cat "$report"; }
    done
    echo "== $name: FAILED" >&2
    exit 1
  fi
  echo "== $name: passed in $(( $(date +%s) - started )) s"
}
ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:log_path=${build_dir}-asan/sanitizer-reports/asan" \
LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=${build_dir}-asan/sanitizer-reports/ubsan" \
  sanitized asan address,undefined "" "$@"
tsan_regex="^($(IFS='|'; echo "${tsan_tests[*]}"))\$"
TSAN_OPTIONS="suppressions=$root/tests/sanitizers/tsan.supp:halt_on_error=1:second_deadlock_stack=1:log_path=${build_dir}-tsan/sanitizer-reports/tsan" \
  sanitized tsan thread "${tsan_tests[*]}" -R "$tsan_regex" "$@"
