#!/usr/bin/env bash
# The batch pipeline on a large simulated store (issue 16): `vantage sim survey` scans a
# site from a grid, then `vantage batch` reconstructs it on 1 and on 2 threads. Prints the
# time of each step, the peak RSS and the pose errors against the survey's truth, and
# writes them as OUT/batch_bench.json.
#
#   bench/batch.sh [SITE] [SPACING] [OUT]     default examples/campus, 40 m, out/batch-bench
#
# SCAN_RESOLUTION (degrees, default 0.5) sets the survey's scanner step. The campus at
# 40 m gives hundreds of scans and tens of millions of points; the quad at 25 m, 85 scans
# and 8 M points, takes about 2 minutes per run on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vantage="${VANTAGE:-$root/build/cli/vantage}"
site="${1:-$root/examples/campus}"
spacing="${2:-40}"
out="${3:-$root/out/batch-bench}"
[[ -x "$vantage" ]] || { echo "batch.sh: build first (scripts/build.sh): no $vantage" >&2; exit 2; }
mkdir -p "$out"
store="$out/survey.vantage"
if [[ ! -f "$store" ]]; then
  "$vantage" sim survey "$site" -o "$store" --spacing "$spacing" --scan-resolution "${SCAN_RESOLUTION:-0.5}" \
    --json >"$out/survey.json"
fi
for t in 1 2; do
  rm -rf "$out/threads$t"
  /usr/bin/time -f '%M' -o "$out/threads$t.rss" \
    "$vantage" batch "$store" -o "$out/threads$t" --threads "$t" --truth "$store.truth.json" --json \
    >"$out/threads$t.json"
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
survey = json.load(open(f"{out}/survey.json"))
rows = {}
for t in (1, 2):
    r = json.load(open(f"{out}/threads{t}.json"))
    b = json.load(open(f"{out}/threads{t}/batch.json"))
    err = sorted(s["error_m"] for s in b["scan_results"] if s["status"] == "registered" and "error_m" in s)
    rows[t] = {"time_s": r["time_s"], "total_s": sum(r["time_s"].values()),
               "peak_rss_mb": int(open(f"{out}/threads{t}.rss").read().split()[-1]) / 1024,
               "registered": b["registered"], "scans": b["scans"], "edges": b["edges"], "pairs": b["pairs"],
               "error_median_m": err[len(err) // 2] if err else None,
               "error_p95_m": err[int(0.95 * (len(err) - 1))] if err else None}
steps = list(rows[1]["time_s"])
print(f"{survey['scans']} scans, {survey['points']:,} points")
print(f"{'step':<14}" + "".join(f"{f'{t} thread(s)':>14}" for t in rows) + f"{'speed-up':>10}")
for s in steps + ["total_s"]:
    a = rows[1]["time_s"].get(s, rows[1].get(s)) if s != "total_s" else rows[1]["total_s"]
    b = rows[2]["time_s"].get(s, rows[2].get(s)) if s != "total_s" else rows[2]["total_s"]
    print(f"{s:<14}{a:>13.1f}s{b:>13.1f}s{(a / b if b else 0):>9.2f}x")
for t, r in rows.items():
    print(f"{t} thread(s): {r['registered']} of {r['scans']} registered, {r['edges']} of {r['pairs']} links as edges, "
          f"error median {1000 * (r['error_median_m'] or 0):.0f} mm, p95 {1000 * (r['error_p95_m'] or 0):.0f} mm, "
          f"peak RSS {r['peak_rss_mb']:.0f} MB")
json.dump({"survey": survey, "runs": rows}, open(f"{out}/batch_bench.json", "w"), indent=1)
PY
