#!/usr/bin/env bash
# Builds Vantage with its tests (scripts/build.sh does all the set-up) and runs the
# whole suite with ctest. Exits non-zero when any test fails.
#
#   scripts/test.sh                               the suite, in build/ (what CI runs)
#   scripts/test.sh --sanitize address,undefined  the whole suite under ASan and UBSan,
#                                                 in build-asan/
#   scripts/test.sh --sanitize thread             the engine, mapping, registration,
#                                                 planning and jobs tests under TSan, in
#                                                 build-tsan/
#
# The sanitizer runs (scripts/test-sanitized.sh) take ctest arguments after the mode,
# e.g. `scripts/test.sh --sanitize thread -R Engine`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
case "${1:-}" in
  --sanitize) shift; exec "$root/scripts/test-sanitized.sh" "$@" ;;
  --sanitize=*) mode="${1#--sanitize=}"; shift; exec "$root/scripts/test-sanitized.sh" "$mode" "$@" ;;
esac
build="${VANTAGE_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh" -DVANTAGE_BUILD_TESTS=ON
cd "$build"
ctest --output-on-failure -j "${VANTAGE_JOBS:-2}" --timeout 600
