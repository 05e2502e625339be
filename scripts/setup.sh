#!/usr/bin/env bash
# Installs the Debian 12 packages frlq needs, only those missing (idempotent; run as root).
#   scripts/setup.sh          build and run dependencies
#   scripts/setup.sh --test   also what the test suite needs (scipy reference, headless Chromium)
set -euo pipefail

packages=(build-essential cmake pkg-config git
          libeigen3-dev libnlopt-cxx-dev coinor-libipopt-dev libceres-dev
          libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
          libgtest-dev libgmock-dev libbenchmark-dev
          libopenmpi-dev openmpi-bin libjs-chart.js libfftw3-dev
          pybind11-dev python3-dev python3-numpy)  # the optional Python module (python/)
if [[ "${1:-}" == "--test" ]]; then
  packages+=(python3-numpy python3-scipy python3-mpmath chromium
            python3-pytest python3-matplotlib  # Python module tests, examples/python
            clang libclang-rt-14-dev)  # sanitizer build and libFuzzer (scripts/build_asan.sh)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
