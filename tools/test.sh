#!/usr/bin/env bash
# The project's test command: set-up, configure (Ninja, ccache), build, run every test (all labels).
# Extra arguments go to ctest (e.g. tools/test.sh -L unit).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

tools/setup-deps.sh

build_dir="${LOSAE_BUILD_DIR:-build}"
jobs="${LOSAE_JOBS:-2}"
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
# Paths relative to the checkout, so another clone of the same commit hits the same cache entries.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"

cmake -S . -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE="${LOSAE_BUILD_TYPE:-RelWithDebInfo}" \
  -DLOSAE_BUILD_TESTS=ON
cmake --build "$build_dir" -j "$jobs"
tools/prepare-data.sh "$build_dir"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
