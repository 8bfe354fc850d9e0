#!/usr/bin/env bash
# Fuzzing (issue 17, fuzz/README.md): builds the libFuzzer targets of fuzz/ with clang-14,
# ASan and UBSan in build-fuzz/ (or $VANTAGE_FUZZ_BUILD_DIR), then runs TARGET, or every
# target in turn, for SECONDS each (default 60), one at a time under nice:
#
#   scripts/fuzz.sh [TARGET|all] [SECONDS]
#
# Each run starts from the committed seeds (fuzz/corpus/TARGET) and the regressions,
# adds what it finds to a working corpus in the build folder (never to the committed
# one), uses fuzz/dict/TARGET.dict when there is one, and stops at the first finding,
# whose input lands in build-fuzz/findings/TARGET/. Limits: -rss_limit_mb=2048 and
# -timeout=2 (seconds per input). Extra libFuzzer flags: FUZZ_FLAGS="-runs=1000000".
# It prints one line per target (executions, exec/s, cov, ft, peak RSS) and keeps them
# in build-fuzz/summary.tsv; the whole log of each run is in build-fuzz/logs/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_FUZZ_BUILD_DIR:-$root/build-fuzz}"
target="${1:-all}"
seconds="${2:-60}"

"$root/scripts/install-deps.sh" clang-14 libfuzzer-14-dev
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  # -O1 without NDEBUG: assertions stay on, and the sanitizers' reports stay readable.
  cmake -S "$root" -B "$build" -G Ninja -DVANTAGE_FUZZ=ON -DVANTAGE_BUILD_TESTS=OFF \
    -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 >/dev/null
fi
mapfile -t all < <(sed -n 's/^vantage_fuzz_target(\([a-z_]*\).*/\1/p' "$root/fuzz/CMakeLists.txt")
if [[ "$target" == all ]]; then targets=("${all[@]}"); else targets=("$target"); fi
for t in "${targets[@]}"; do
  if [[ ! " ${all[*]} " == *" $t "* ]]; then
    echo "fuzz.sh: no target '$t' (targets: ${all[*]})" >&2
    exit 2
  fi
done
nice -n 10 cmake --build "$build" -j "${VANTAGE_JOBS:-1}" --target "${targets[@]/#/fuzz_}"

# Real files from the shared data folder seed the working corpus too (they are not
# copied into the tree: ../shared/data/README.md): small ones whole, large ones cut.
shared="${VANTAGE_SHARED_DATA:-$root/../shared/data}"
real_seeds() {  # TARGET DIR
  local t=$1 dir=$2
  [[ -d "$shared" ]] || return 0
  case $t in
    tsplib) cp -f "$shared"/tsplib/*.tsp "$dir"/ 2>/dev/null || true ;;
    points_pcd) cp -f "$shared"/registration/pcl/*.pcd "$dir"/ 2>/dev/null || true ;;
    points_ply)  # the first 300 points of a real Cyberware scan, its header's count cut to match
      [[ -f "$shared/registration/bunny/bun000.ply" ]] &&
        awk 'h && n++ >= 300 {exit} /^element vertex/ {$3 = 300} {print} /^end_header/ {h = 1}' \
          "$shared/registration/bunny/bun000.ply" >"$dir/bun000-300.ply" ;;
    ujiindoorloc)
      [[ -f "$shared/wifi/ujiindoorloc-training.csv.gz" ]] &&
        { zcat "$shared/wifi/ujiindoorloc-training.csv.gz" | head -4 >"$dir/uji-head.csv" || true; } ;;
  esac
  return 0
}

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
mkdir -p "$build/logs"
status=0
for t in "${targets[@]}"; do
  work="$build/corpus/$t" findings="$build/findings/$t/"
  mkdir -p "$work" "$findings"
  real_seeds "$t" "$work"
  seeds=("$root/fuzz/corpus/$t")
  [[ -d "$root/fuzz/regressions/$t" ]] && seeds+=("$root/fuzz/regressions/$t")
  dict=()
  [[ -f "$root/fuzz/dict/$t.dict" ]] && dict=("-dict=$root/fuzz/dict/$t.dict")
  log="$build/logs/$t.log"
  set +e
  # shellcheck disable=SC2086
  (cd "$build" && nice -n 10 "$build/fuzz/fuzz_$t" -rss_limit_mb=2048 -timeout=2 \
    -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$findings" \
    "${dict[@]}" ${FUZZ_FLAGS:-} "$work" "${seeds[@]}") >"$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)
  line="$t	runs ${runs:-?}	exec/s ${speed:-?}	${cov:-cov: ? ft: ?}	rss ${rss:-?} MB	rc $rc"
  echo "$line" | tee -a "$build/summary.tsv"
  if ((rc != 0)); then
    echo "fuzz.sh: $t found something: see $log and $findings" >&2
    status=1
  fi
done
exit $status
