#!/usr/bin/env bash
# Builds Vantage with its tests (scripts/build.sh does all the set-up) and runs the
# whole suite with ctest. Exits non-zero when any test fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh" -DVANTAGE_BUILD_TESTS=ON
cd "$build"
ctest --output-on-failure -j "${VANTAGE_JOBS:-2}" --timeout 600
