#!/usr/bin/env bash
# The main job. Sets up, builds, and runs what the system can do so far on the default farm.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

tools/setup-deps.sh
build_dir="${LOSAE_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${LOSAE_BUILD_TYPE:-RelWithDebInfo}" >/dev/null
cmake --build "$build_dir" -j "${LOSAE_JOBS:-2}"

world="${LOSAE_WORLD:-tools/worlds/campus_farm.json}"
echo
echo "== The farm"
"$build_dir/tools/losae/losae" world check "$world"
