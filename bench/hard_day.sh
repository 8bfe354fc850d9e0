#!/usr/bin/env bash
# A hard day on the quad (issue 17, section 4): the mission on examples/quad with 20 %
# scan failures, the GPS off half the time (60 s off, 60 s on, in robot seconds, from the
# start) and unmapped obstacles on the first 5 legs of the tour; the mission's defaults
# otherwise (none tuned for this). It must finish and reach at least 95 % of the site's
# coverage ceiling (issue 11). Too slow for ctest (minutes per run): run it by hand.
#
#   bench/hard_day.sh [OUT] [SEEDS]      default OUT=out/hard-day, SEEDS="1"
#
# Prints one line per seed (finished, coverage, share of the ceiling, views, faults met,
# wall time) and exits 1 when a run does not finish or stays below 95 % of the ceiling.
# Needs a build (scripts/build.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vantage="${VANTAGE:-$root/build/cli/vantage}"
out="${1:-$root/out/hard-day}"
seeds="${2:-1}"
[[ -x "$vantage" ]] || { echo "hard_day: build first (scripts/build.sh): no $vantage" >&2; exit 2; }
mkdir -p "$out"
gps=""
for ((t = 0; t < 40000; t += 120)); do gps+="${gps:+;}$t:$((t + 60))"; done
inject="scanner-fail=0.2,gps-off=$gps,block=5"
status=0
for seed in $seeds; do
  dir="$out/seed$seed"
  rm -rf "$dir"
  start=$SECONDS
  set +e
  (cd "$root" && "$vantage" mission examples/quad -o "$dir" --seed "$seed" --inject "$inject" \
    --cache-dir "$out/cache" "${@:3}") >"$dir.log" 2>&1
  rc=$?
  set -e
  wall=$((SECONDS - start))
  if [[ ! -f "$dir/summary.json" ]]; then
    echo "seed $seed: exit $rc, no summary after $wall s (see $dir.log)"
    status=1
    continue
  fi
  python3 - "$dir/summary.json" "$seed" "$wall" "$rc" <<'PY' || status=1
import json, sys
s = json.load(open(sys.argv[1]))
seed, wall, rc = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
c = s["coverage"]
share = c.get("of_ceiling")
views = s["stages"]
f = s.get("faults", {})
print(f"seed {seed}: exit {rc}, finished {s['finished']} ({s['stop_reason']}), coverage {100*c['surface']:.2f} %"
      f" of a ceiling of {100*(c.get('ceiling') or 0):.2f} % = {100*(share or 0):.1f} % of it;"
      f" views {views['stage1']['views']} + {views['stage2']['views']}, {s['distance_m']/1000:.2f} km;"
      f" faults {json.dumps(f, sort_keys=True)}; {wall} s wall")
ok = rc == 0 and s["finished"] and share is not None and share >= 0.95
sys.exit(0 if ok else 1)
PY
done
exit $status
