#!/usr/bin/env bash
# The mission over ROS against the mission in process (issue 18), on sites and seeds of
# your choice: for each, `vantage mission` with the simulator in process, then
# `vantage mission --robot ros` against `vantage sim ros --at` the printed start, on a
# roscore of its own (a free port from 11400 up, ROS_IP 127.0.0.1), and the two summaries
# compared view by view: status, points, the estimated position, the faults, the coverage.
#
#   bench/ros_vs_in_process.sh OUT "SITE:SEED:VIEWS ..."
#   bench/ros_vs_in_process.sh /tmp/ros "examples/oldtown:2:15 examples/quad:3:15"
#
# Needs a build with ROS (build/cli/vantage, VANTAGE_WITH_ROS) and roscore on PATH.
# Prints one line per run and exits 1 when any run differs.
set -u
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:?usage: bench/ros_vs_in_process.sh OUT \"SITE:SEED:VIEWS ...\"}"
runs="${2:?usage: bench/ros_vs_in_process.sh OUT \"SITE:SEED:VIEWS ...\"}"
V="${VANTAGE:-$root/build/cli/vantage}"
mkdir -p "$out"
status=0
port=11400
for run in $runs; do
  IFS=: read -r site seed views <<<"$run"
  dir="$out/$(basename "$site")-s$seed-v$views"
  rm -rf "$dir" && mkdir -p "$dir"
  common=(--seed "$seed" --max-views "$views" --threads 2)
  t0=$SECONDS
  "$V" mission "$site" -o "$dir/in" "${common[@]}" >/dev/null 2>"$dir/in.err" || { echo "$run: the in-process mission failed ($dir/in.err)"; status=1; continue; }
  t_in=$((SECONDS - t0))
  while (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; do port=$((port + 1)); done
  export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$dir/roshome"
  roscore -p "$port" >"$dir/core.log" 2>&1 &
  core=$!
  for _ in $(seq 1 100); do rosnode list >/dev/null 2>&1 && break; sleep 0.2; done
  t0=$SECONDS
  "$V" mission "$site" -o "$dir/ros" "${common[@]}" --robot ros >/dev/null 2>"$dir/ros.err" &
  mission=$!
  for _ in $(seq 1 1200); do grep -q "the mission starts from" "$dir/ros.err" && break; sleep 0.5; done
  at=$(grep -o "the mission starts from [^ ]*" "$dir/ros.err" | awk '{print $5}')
  "$V" sim ros "$site" --at "$at" --seed "$seed" --threads 2 >/dev/null 2>"$dir/node.err" &
  node=$!
  wait "$mission"
  rc=$?
  t_ros=$((SECONDS - t0))
  kill -INT "$node" 2>/dev/null; wait "$node" 2>/dev/null
  kill -INT "$core" 2>/dev/null; wait "$core" 2>/dev/null
  port=$((port + 1))
  if [[ $rc -ne 0 ]]; then echo "$run: the mission over ROS failed ($dir/ros.err)"; status=1; continue; fi
  python3 - "$dir" "$run" "$t_in" "$t_ros" <<'PY' || status=1
import json, math, sys
d, run, t_in, t_ros = sys.argv[1:]
a = json.load(open(d + "/in/summary.json"))
b = json.load(open(d + "/ros/summary.json"))
differ, gap = [], 0.0
for i, (va, vb) in enumerate(zip(a["views"], b["views"])):
    pa, pb = va.get("position_estimated"), vb.get("position_estimated")
    g = math.dist(pa, pb) if pa and pb else 0.0
    gap = max(gap, g)
    if va["status"] != vb["status"] or va.get("points") != vb.get("points") or g > 1e-6:
        differ.append(i)
same = (len(a["views"]) == len(b["views"]) and not differ and a["faults"] == b["faults"]
        and a["coverage"]["surface"] == b["coverage"]["surface"] and a["stop_reason"] == b["stop_reason"])
print(f"{run}: {len(a['views'])} views, {a['faults'].get('paths_blocked', 0)} blocked paths; "
      f"views that differ {len(differ)} {differ[:5]}; worst estimate gap {gap:.3g} m; "
      f"surface coverage {a['coverage']['surface']:.6f} / {b['coverage']['surface']:.6f}; "
      f"{t_in} s in process, {t_ros} s over ROS: {'same' if same else 'DIFFERENT'}")
sys.exit(0 if same else 1)
PY
done
exit $status
