#!/usr/bin/env bash
# The sanitizer runs of issue 17 (scripts/test.sh --sanitize MODE [CTEST ARGS...]):
#
#   address,undefined  every target built with ASan and UBSan in build-asan/ (or
#                      $VANTAGE_SANITIZE_BUILD_DIR), then the whole suite
#   thread             the CLI and the engine, mapping, registration, planning and jobs
#                      test executables built with TSan in build-tsan/, then the tests
#                      labelled with those modules
#
# gcc, -O1 -g (NDEBUG as in Release). The system libraries are not instrumented; what
# they do is suppressed only where a report's frames are theirs, each suppression with
# its reason, in test/sanitizers/. Under TSan, TBB's task hand-offs happen inside
# libtbb, which TSan cannot see into, so every task would race with the thread that
# spawned it: the run builds oneTBB itself with TSan (the version Debian ships) and puts
# it before the system's (onetbb_tsan below). Not part of CI: the builds take hours on two
# cores. Prints the test count and the time at the end.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:?usage: scripts/test.sh --sanitize address,undefined|thread [ctest args]}"
shift
supp="$root/test/sanitizers"
case "$mode" in
  address,undefined | undefined,address) name=asan ;;
  thread) name=tsan ;;
  *) echo "test.sh: --sanitize takes address,undefined or thread, not '$mode'" >&2; exit 2 ;;
esac
build="${VANTAGE_SANITIZE_BUILD_DIR:-$root/build-$name}"
jobs="${VANTAGE_JOBS:-2}"
"$root/scripts/install-deps.sh"
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true

# oneTBB built with -fsanitize=thread into $build/onetbb, from $VANTAGE_ONETBB_SOURCE (a
# checkout or a git repository) or a clone of the tag of the installed libtbb-dev.
onetbb_tsan() {
  local prefix="$build/onetbb" src="$build/onetbb-src"
  [[ -f "$prefix/lib/cmake/TBB/TBBConfig.cmake" ]] && return 0
  local version
  version="$(dpkg-query -W -f='${Version}' libtbb-dev | sed 's/-.*//')"
  rm -rf "$src"
  if [[ -n "${VANTAGE_ONETBB_SOURCE:-}" && -f "${VANTAGE_ONETBB_SOURCE}/CMakeLists.txt" ]]; then
    src="$VANTAGE_ONETBB_SOURCE"
  else
    git clone --quiet --depth 1 --branch "v$version" \
      "${VANTAGE_ONETBB_SOURCE:-https://github.com/oneapi-src/oneTBB.git}" "$src"
  fi
  cmake -S "$src" -B "$build/onetbb-build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBBMALLOC_BUILD=OFF \
    -DTBB_STRICT=OFF -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib >/dev/null
  nice -n 10 cmake --build "$build/onetbb-build" -j "$jobs"
  cmake --install "$build/onetbb-build" >/dev/null
}

args=(-DVANTAGE_BUILD_TESTS=ON "-DVANTAGE_SANITIZE=$mode" -DCMAKE_BUILD_TYPE=Release
      "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG")
targets=()
labels=()
if [[ "$mode" == thread ]]; then
  onetbb_tsan
  args+=("-DTBB_DIR=$build/onetbb/lib/cmake/TBB" "-DCMAKE_BUILD_RPATH=$build/onetbb/lib")
  # libopenvdb, libembree and PCL load libtbb.so.12 by name: the instrumented one first.
  export LD_LIBRARY_PATH="$build/onetbb/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  targets=(--target vantage engine_tests mapping_tests registration_tests planning_tests jobs_tests)
  labels=(-L '^(engine|mapping|registration|planning|jobs)$')
fi
generator=()
if command -v ninja >/dev/null && [[ ! -f "$build/CMakeCache.txt" ]]; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build" "${generator[@]}" "${args[@]}" >/dev/null
built=$SECONDS
nice -n "${VANTAGE_NICE:-10}" cmake --build "$build" -j "$jobs" "${targets[@]}"
echo "test.sh --sanitize $mode: built in $((SECONDS - built)) s" >&2

# Reports fail the test: ASan aborts at the first error, UBSan halts, LeakSanitizer and
# TSan end the process with a non-zero status; the CLI children inherit the options.
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export TSAN_OPTIONS="suppressions=$supp/tsan.supp:second_deadlock_stack=1:history_size=4${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
cd "$build"
start=$(date +%s)
set +e
nice -n "${VANTAGE_NICE:-10}" ctest --output-on-failure -j "$jobs" "${labels[@]}" "$@" | tee "$build/ctest.log"
rc=${PIPESTATUS[0]}
set -e
echo "test.sh --sanitize $mode: $(grep -Eo '[0-9]+% tests passed.*' "$build/ctest.log" | tail -1)," \
  "$(( $(date +%s) - start )) s" >&2
exit "$rc"
