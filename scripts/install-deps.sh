#!/usr/bin/env bash
# Installs the Debian 12 packages wetbase needs to build and test, and nothing else.
# Idempotent: packages already present are skipped. Runs as root (no sudo needed) or via sudo.
set -euo pipefail

packages=(
  cmake g++ make pkg-config          # toolchain
  libeigen3-dev                      # calib: least squares
  libnlopt-cxx-dev                   # calib: translation fits (C++ interface)
  libsqlite3-dev                     # db: embedded result store
  libcpp-httplib-dev                 # service: HTTP API
  nlohmann-json3-dev                 # service: scene and API JSON
  catch2                             # tests (Catch2 v2)
  python3                            # tests/cli/branch_cycle.sh and the bench/ scripts
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  as_root=(sudo)
fi
echo "install-deps: installing with apt-get: ${missing[*]}"
"${as_root[@]}" apt-get update -q
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install-deps: done"
