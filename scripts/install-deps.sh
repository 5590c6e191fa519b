#!/usr/bin/env bash
# Installs what mechsynth needs to build and test on Debian 12, as root.
# Only missing packages are installed; nothing else on the system changes.
set -euo pipefail
packages=(cmake g++ make dpkg-dev libsundials-dev libsuitesparse-dev libeigen3-dev libnlopt-cxx-dev
          doctest-dev libcli11-dev nlohmann-json3-dev libxxhash-dev clang libclang-rt-14-dev
          libopenmpi-dev openmpi-bin
          pybind11-dev python3-dev python3-numpy python3-pytest python3-torch libopenblas0-pthread
          chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# An optimised build of the same SUNDIALS, from Debian's source package.
bash "$(dirname "$0")/build-sundials.sh"

# playwright-core for the view's browser tests, at the version its lock file
# pins (it drives the system's Chromium and downloads no browser).
npm ci --prefix "$(dirname "$0")/../tests/browser" --no-audit --no-fund --loglevel=error >/dev/null
