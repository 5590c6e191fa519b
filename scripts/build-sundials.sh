#!/usr/bin/env bash
# Builds an optimised SUNDIALS (IDAS, serial vector, dense/sparse matrices,
# KLU) from Debian's own source package into PREFIX (default .deps/sundials).
#
# Why: Debian 12's libsundials-dev is compiled without optimisation (its
# rules pass -DCMAKE_C_FLAGS=-fcommon, which drops -O2); the same 6.4.1 at
# -O3 integrates 2-3x faster. The source comes from Debian through a
# temporary apt configuration derived from the system's deb entries; the
# system's apt configuration is left untouched.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
prefix=${1:-$here/.deps/sundials}
version=$(dpkg-query -W -f='${Version}' libsundials-dev)
# The stamp names what the build holds beyond the libraries (the header below).
stamp="$prefix/.mechsynth-built-from-$version+senswrapper"
[ -f "$stamp" ] && exit 0

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/apt/lists/partial" "$work/src"
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] && sed 's/^Types: deb$/Types: deb-src/' "$f" > "$work/apt/$(basename "$f")"
done
if [ -f /etc/apt/sources.list ]; then
  grep -E '^deb ' /etc/apt/sources.list | sed 's/^deb /deb-src /' > "$work/apt/sources.list" || true
fi
apt_opts=(-o Dir::Etc::SourceList="$work/apt/sources.list" -o Dir::Etc::SourceParts="$work/apt"
          -o Dir::State::Lists="$work/apt/lists" -o APT::Sandbox::User=root)
touch "$work/apt/sources.list"
echo "fetching the Debian source of sundials $version" >&2
apt-get "${apt_opts[@]}" update -qq
(cd "$work/src" && apt-get "${apt_opts[@]}" source -qq --download-only "sundials=$version" >/dev/null)
dpkg-source -x --no-check "$work/src"/sundials_*.dsc "$work/src/sundials" >/dev/null

echo "building IDAS at -O3 into $prefix" >&2
cmake -S "$work/src/sundials" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_FLAGS_RELEASE="-O3 -DNDEBUG" -DCMAKE_INSTALL_PREFIX="$prefix" \
  -DBUILD_ARKODE=OFF -DBUILD_CVODE=OFF -DBUILD_CVODES=OFF -DBUILD_IDA=OFF -DBUILD_IDAS=ON -DBUILD_KINSOL=OFF \
  -DBUILD_SHARED_LIBS=OFF -DBUILD_STATIC_LIBS=ON -DCMAKE_POSITION_INDEPENDENT_CODE=ON \
  -DEXAMPLES_ENABLE_C=OFF -DEXAMPLES_INSTALL=OFF -DBUILD_FORTRAN_MODULE_INTERFACE=OFF \
  -DENABLE_KLU=ON -DKLU_INCLUDE_DIR=/usr/include/suitesparse -DKLU_LIBRARY_DIR=/usr/lib/x86_64-linux-gnu \
  >"$work/configure.log" 2>&1 || { tail -40 "$work/configure.log" >&2; exit 1; }
log="$work/build.log"
cmake --build "$work/build" -j"$(nproc)" >"$log" 2>&1 || { tail -40 "$log" >&2; exit 1; }
rm -rf "$prefix"
cmake --install "$work/build" >"$log" 2>&1 || { tail -40 "$log" >&2; exit 1; }
# The layout of the staggered sensitivity corrector's vectors, which SUNDIALS
# keeps in its source tree's include/ without installing it: the engine
# solves all sensitivity systems in one call with it (fresh_newton.cpp).
install -m 644 "$work/src/sundials/include/sundials/sundials_nvector_senswrapper.h" "$prefix/include/sundials/"
touch "$stamp"
