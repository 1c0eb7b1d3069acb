#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs (DESIGN §7). Idempotent: checks what is missing
# and installs only that, so a second run takes seconds.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache git pkg-config curl ca-certificates
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto
  libabsl-dev
  nlohmann-json3-dev
  prometheus-cpp-dev civetweb libcivetweb-dev prometheus
  libcurl4-openssl-dev
  libsqlite3-dev
  libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3
)

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup-deps: done"
