#!/usr/bin/env bash
# The mission on real OpenStreetMap sites (issue 14): a mission-size crop of each extract
# in ../shared/data/osm (© OpenStreetMap contributors, ODbL 1.0), seeds 1-3 each, with the
# mission's defaults. Prints one row per run and the mean and worst per figure, and
# writes them as JSON (OUT/real_sites.json) and Markdown (OUT/real_sites.md).
#
#   bench/real_sites.sh [OUT] [SEEDS] [SITES]   default OUT=out/real-sites, SEEDS="1 2 3",
#                                               SITES: all five, in this order (or e.g. "hamburg oulu")
#
# VANTAGE_MISSION_ARGS adds mission flags to every run (e.g. "--config my.json") to try a
# setting against the defaults.
#
# Needs a build (scripts/build.sh). Each mission takes 2-7 minutes on 2 cores alone, the
# first of a site more for its coverage ceiling (cached in OUT/cache for the other seeds).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vantage="${VANTAGE:-$root/build/cli/vantage}"
data="${VANTAGE_SHARED_DATA:-$root/../shared/data}/osm"
out="${1:-$root/out/real-sites}"
seeds="${2:-1 2 3}"
only="${3:-}"
read -r -a extra <<<"${VANTAGE_MISSION_ARGS:-}"
[[ -x "$vantage" ]] || { echo "real_sites: build first (scripts/build.sh): no $vantage" >&2; exit 2; }
[[ -d "$data" ]] || { echo "real_sites: no OSM extracts in $data" >&2; exit 2; }
mkdir -p "$out"

# Name, extract, and a box of 30-50 buildings near its middle (lon0,lat0,lon1,lat1).
sites=(
  "porto terraced-centre-porto.osm -8.6262,41.1501,-8.6228,41.1527"
  "oulu campus-oulu.osm 25.4620,65.0570,25.4732,65.0617"
  "higashimurayama residential-higashimurayama.osm 139.4653,35.7587,139.4671,35.7602"
  "hamburg residential-allotments-hamburg.osm 9.9370,53.5951,9.9417,53.5979"
  "cuenca historic-centre-cuenca.osm -79.0055,-2.8983,-79.0036,-2.8964"
)

if [[ -n "$only" ]]; then  # the named sites, in the order named
  picked=()
  for want in $only; do
    found=""
    for s in "${sites[@]}"; do [[ "${s%% *}" == "$want" ]] && { picked+=("$s"); found=1; }; done
    [[ -n "$found" ]] || { echo "real_sites: no site '$want' (porto oulu higashimurayama hamburg cuenca)" >&2; exit 2; }
  done
  sites=("${picked[@]}")
fi

for s in "${sites[@]}"; do
  read -r name file bbox <<<"$s"
  "$vantage" map crop "$data/$file" --bbox "$bbox" -o "$out/$name.osm" >/dev/null
  for seed in $seeds; do
    dir="$out/$name-seed$seed"
    [[ -f "$dir/summary.json" ]] && continue  # rerun by deleting the folder
    rm -rf "$dir"
    start=$SECONDS
    "$vantage" mission "$out/$name.osm" -o "$dir" --seed "$seed" --compare-baseline --cache-dir "$out/cache" "${extra[@]}" >"$dir.log" 2>&1 || true
    echo "{\"wall_s\": $((SECONDS - start))}" >"$dir.time.json"
  done
done

python3 - "$out" "$seeds" "${sites[@]}" <<'PY'
import json, sys, os, statistics
out, seeds, sites = sys.argv[1], sys.argv[2].split(), [s.split()[0] for s in sys.argv[3:]]
rows = []
for name in sites:
    for seed in seeds:
        d = f"{out}/{name}-seed{seed}"
        try:
            s = json.load(open(f"{d}/summary.json"))
        except (OSError, ValueError):
            rows.append({"site": name, "seed": int(seed), "failed": open(f"{d}.log").read()[-300:]})
            continue
        st1 = s["stages"]["stage1"]
        scans = [v for v in s["views"] if v["status"] == "scanned"]
        batch = (s.get("model") or {}).get("batch_registration") or {}
        registered = batch.get("registered", 0)
        cov, cov_true = s["coverage"]["surface"], s["coverage"]["surface_true_poses"]
        pe = s.get("pose_errors") or {}
        rows.append({
            "site": name, "seed": int(seed),
            "stage1_scanned_pct": 100 * st1["views_scanned"] / max(1, st1["views_planned"]),
            "views": len(scans),
            "registration_failed_pct": 100 * (1 - registered / max(1, batch.get("scans", len(scans)))),
            "graph_registered_pct": 100 * batch.get("registered_by_graph", registered) / max(1, batch.get("scans", len(scans))),
            "map_registered_pct": 100 * batch.get("registered_to_map_only", 0) / max(1, batch.get("scans", len(scans))),
            "coverage_pct": 100 * cov,
            "coverage_true_poses_pct": 100 * cov_true if cov_true is not None else None,
            "ceiling_pct": 100 * s["coverage"]["ceiling"] if s["coverage"].get("ceiling") is not None else None,
            "of_ceiling_pct": 100 * s["coverage"]["of_ceiling"] if s["coverage"].get("of_ceiling") is not None else None,
            "coverage_loss_points": 100 * (cov_true - cov) if cov_true is not None else None,
            "pose_error_p95_mm": 1000 * pe["p95_translation_m"] if pe.get("p95_translation_m") is not None else None,
            "blocked_by_map": s["faults"].get("blocked_by_map", 0),
            "obstacles_added": len(s["obstacles_added"]),
            "views_inside_buildings": sum(1 for v in s["views"] if "inside" in v.get("skip_reason", "")),
            "stopped_by_itself": bool(s["finished"]) and "budget" not in s["stop_reason"] and "limit" not in s["stop_reason"],
            "stop_reason": s["stop_reason"],
            "wall_s": json.load(open(f"{d}.time.json"))["wall_s"],
            # The mission itself: the evaluation's own work (the ceiling, the baselines) left out.
            "mission_s": s["time_s"]["total"] - s["time_s"].get("ceiling", 0) - s["time_s"].get("baseline", 0),
        })
keys = ["stage1_scanned_pct", "views", "registration_failed_pct", "graph_registered_pct", "map_registered_pct", "coverage_pct", "coverage_true_poses_pct",
        "ceiling_pct", "of_ceiling_pct", "coverage_loss_points", "pose_error_p95_mm", "blocked_by_map", "obstacles_added", "views_inside_buildings", "wall_s", "mission_s"]
worst_is_max = {"registration_failed_pct", "map_registered_pct", "coverage_loss_points", "pose_error_p95_mm", "blocked_by_map",
                "obstacles_added", "views_inside_buildings", "wall_s", "mission_s", "views"}
ok = [r for r in rows if "failed" not in r]
summary = {}
for k in keys:
    vals = [r[k] for r in ok if r.get(k) is not None]
    if vals:
        summary[k] = {"mean": statistics.fmean(vals), "worst": (max if k in worst_is_max else min)(vals)}
json.dump({"runs": rows, "summary": summary, "failed_runs": len(rows) - len(ok)}, open(f"{out}/real_sites.json", "w"), indent=1)
head = ["site", "seed", "stage-1 scanned %", "views", "reg. failed %", "by graph %", "to map only %", "coverage %", "true poses %", "ceiling %", "of ceiling %", "loss pts",
        "pose p95 mm", "blocked by map", "obstacles", "stopped by itself", "time s", "mission s"]
lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
f = lambda v, d=1: "-" if v is None else (f"{v:.{d}f}" if isinstance(v, float) else str(v))
for r in rows:
    if "failed" in r:
        lines.append(f"| {r['site']} | {r['seed']} | run failed: {r['failed'][-80:].strip()} |")
        continue
    lines.append("| " + " | ".join([r["site"], str(r["seed"]), f(r["stage1_scanned_pct"]), f(r["views"]),
        f(r["registration_failed_pct"]), f(r["graph_registered_pct"]), f(r["map_registered_pct"]), f(r["coverage_pct"]), f(r["coverage_true_poses_pct"]),
        f(r["ceiling_pct"]), f(r["of_ceiling_pct"]), f(r["coverage_loss_points"], 2),
        f(r["pose_error_p95_mm"], 0), f(r["blocked_by_map"]), f(r["obstacles_added"]),
        "yes" if r["stopped_by_itself"] else "no: " + r["stop_reason"], f(r["wall_s"], 0), f(r["mission_s"], 0)]) + " |")
for label, pick in (("mean", "mean"), ("worst", "worst")):
    cells = [label, ""]
    for k in ["stage1_scanned_pct", "views", "registration_failed_pct", "graph_registered_pct", "map_registered_pct",
              "coverage_pct", "coverage_true_poses_pct", "ceiling_pct", "of_ceiling_pct",
              "coverage_loss_points", "pose_error_p95_mm", "blocked_by_map", "obstacles_added"]:
        cells.append(f(summary[k][pick], 2 if k == "coverage_loss_points" else 1) if k in summary else "-")
    cells.append(f"{sum(r['stopped_by_itself'] for r in ok)}/{len(rows)}" if pick == "mean" else "")
    cells.append(f(summary["wall_s"][pick], 0) if "wall_s" in summary else "-")
    cells.append(f(summary["mission_s"][pick], 0) if "mission_s" in summary else "-")
    lines.append("| **" + " | ".join(cells) + "** |")
open(f"{out}/real_sites.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
