#!/usr/bin/env bash
# Installs the packages (scripts/install-deps.sh), configures and builds Vantage in
# build/ (or $VANTAGE_BUILD_DIR). Extra arguments go to cmake's configure step.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_BUILD_DIR:-$root/build}"
"$root/scripts/install-deps.sh"
# ccache (used by CMakeLists.txt when present) keys on paths relative to the checkout, so
# that a fresh clone elsewhere, as CI makes, still hits the cache.
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true
generator=()
if command -v ninja >/dev/null && [[ ! -f "$build/CMakeCache.txt" ]]; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j "${VANTAGE_JOBS:-2}"
