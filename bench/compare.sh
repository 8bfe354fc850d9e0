#!/usr/bin/env bash
# Every hot path against its baseline, in one run (issue 19, part 1): runs each ratio
# benchmark of bench/ once (voxel integration vs OctoMap, ICP vs PCL, the simulated
# scanner's rays/s, the NBV tally vs brute force, scan store ingest/read vs PCL's PCD,
# stage-1 planning vs its all-segments sweep, TSDF vs its serial reference, the engine vs
# raw tbb::task_group), each baseline the one the benchmark measures in the same process.
# Prints one table (hot path, input, Vantage, baseline, ratio, issue 19's goal, met, peak
# RSS of the benchmark's process) and writes it as OUT/compare.json and OUT/compare.md;
# each benchmark's own output is kept in OUT/logs.
#
#   bench/compare.sh [--quick] [OUT]      default OUT=out/compare
#
# Builds the benchmarks it runs in $VANTAGE_BUILD_DIR (default build/), turning
# VANTAGE_BUILD_BENCH on there when it is off. --quick (for reviews: smaller inputs, fewer
# repetitions, no extra rows) takes about 1.5 minutes on 2 cores (85-98 s at load average
# 6-10), the full run about 5 minutes (4 min 37 s at load 8-10) and adds the roadmap, WiFi
# and image-localization searches. Ratio = the baseline's time over Vantage's (above 1:
# Vantage is faster). Absolute times depend on what else the machine runs; each ratio's
# two sides run in the same process.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_BUILD_DIR:-$root/build}"
quick=0
out=""
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) echo "compare: unknown option $a (usage: bench/compare.sh [--quick] [OUT])" >&2; exit 2 ;;
    *) out="$a" ;;
  esac
done
out="${out:-$root/out/compare}"
logs="$out/logs"
mkdir -p "$logs"
rm -f "$logs"/*

benches=(voxel icp sim nbv store plan_views tsdf engine)
((quick)) || benches+=(roadmap wifi topo_localization)

# Build what is missing or out of date (ccache keys on paths relative to the checkout).
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  generator=()
  command -v ninja >/dev/null && generator=(-G Ninja)
  cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DVANTAGE_BUILD_BENCH=ON >/dev/null
elif ! grep -q '^VANTAGE_BUILD_BENCH:BOOL=ON' "$build/CMakeCache.txt"; then
  echo "compare: turning VANTAGE_BUILD_BENCH on in $build" >&2
  cmake -S "$root" -B "$build" -DVANTAGE_BUILD_BENCH=ON >/dev/null
fi
targets=()
for b in "${benches[@]}"; do targets+=("${b}_bench"); done
cmake --build "$build" -j "${VANTAGE_JOBS:-2}" --target "${targets[@]}" >"$logs/build.txt" 2>&1 ||
  { tail -20 "$logs/build.txt" >&2; echo "compare: build failed (log: $logs/build.txt)" >&2; exit 1; }

# Peak RSS of each benchmark's process, in KiB: GNU time if installed, else Python.
if [[ -x /usr/bin/time ]]; then
  measure=(/usr/bin/time -f %M -o)
else
  measure=(python3 -c 'import resource, subprocess, sys
rc = subprocess.call(sys.argv[2:])
open(sys.argv[1], "w").write("%d\n" % resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
sys.exit(rc)')
fi

# run NAME ARGS...: bench/NAME_bench ARGS, its output in logs/NAME.txt (Google Benchmark's
# JSON in logs/NAME.json), peak RSS, wall time and exit status in logs/NAME.run.
run() {
  local name=$1 rc=0 t0 t1
  shift
  echo "compare: ${name}_bench $*" >&2
  t0=$(date +%s.%N)
  "${measure[@]}" "$logs/$name.rss" "$build/bench/${name}_bench" "$@" >"$logs/$name.txt" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  printf '%s\n' "rc=$rc" "wall_s=$(awk "BEGIN { print $t1 - $t0 }")" "cmd=${name}_bench $*" >"$logs/$name.run"
  ((rc == 0)) || echo "compare: ${name}_bench exited with $rc (log: $logs/$name.txt)" >&2
}
gb() { echo "--benchmark_out=$logs/$1.json"; }  # Google Benchmark's JSON, for the table
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
started=$(date '+%Y-%m-%d %H:%M')
start=$SECONDS
if ((quick)); then
  run voxel 3
  run icp --repeat 1
  run sim "$(gb sim)" --benchmark_filter='single_serial|packets_parallel'
  run nbv 2 8 60
  run store "$(gb store)" --benchmark_filter='VantageIngest/[0-9]+/3|PclPcd|VantageRead'
  run plan_views "$(gb plan_views)" --benchmark_filter='BM_Visibility|/1000/' --benchmark_min_time=0.05
  run tsdf 0.1 1 0.2 30 1
  run engine "$(gb engine)" --benchmark_min_time=0.05
else
  run voxel 9
  run icp --repeat 3
  run sim "$(gb sim)"
  run nbv 2 4 60
  run store "$(gb store)"
  run plan_views "$(gb plan_views)"
  run tsdf
  run engine "$(gb engine)"
  run roadmap "$(gb roadmap)"
  run wifi "$(gb wifi)"
  run topo_localization "$(gb topo_localization)"
fi
mode=$( ((quick)) && echo quick || echo full)
echo "compare: benchmarks took $((SECONDS - start)) s" >&2

python3 - "$out" "$mode" "$started" "$load_before" "$((SECONDS - start))" "${benches[@]}" <<'PY'
import json, os, re, socket, sys

out, mode, now, load_before, total_s, benches = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]), sys.argv[6:]
logs = os.path.join(out, "logs")
load_after = " ".join(open("/proc/loadavg").read().split()[:3])

def text(name):
    return open(os.path.join(logs, name + ".txt"), errors="replace").read()

def gbench(name):
    """Google Benchmark's JSON output: run name -> entry."""
    d = json.load(open(os.path.join(logs, name + ".json")))
    return {b["name"]: b for b in d["benchmarks"] if b.get("run_type", "iteration") == "iteration"}

def process(name):
    info = {"rc": None, "wall_s": None, "cmd": None, "peak_rss_kib": None}
    try:
        for line in open(os.path.join(logs, name + ".run")):
            k, _, v = line.rstrip("\n").partition("=")
            info[k] = v
        info["rc"], info["wall_s"] = int(info["rc"]), float(info["wall_s"])
        last = [l for l in open(os.path.join(logs, name + ".rss")).read().split("\n") if l.strip()][-1]
        info["peak_rss_kib"] = int(last)
    except (OSError, ValueError, IndexError):
        pass
    return info

def si(x, unit=""):
    for scale, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(x) >= scale:
            return f"{x / scale:.3g} {prefix}{unit}"
    return f"{x:.3g} {unit}".rstrip()

def secs(x):
    return f"{x * 1e3:.3g} ms" if x < 1 else f"{x:.3g} s"

rows = []

def row(bench, hot, inp, vantage, baseline, ratio, goal, met, notes=""):
    rows.append({"benchmark": bench, "hot_path": hot, "input": inp, "vantage": vantage, "baseline": baseline,
                 "ratio": ratio, "goal": goal, "met": met, "notes": notes})

GOAL_VOXEL = "≥ 30x, exact"
GOAL_ICP = "≥ 25x, error ≤ PCL's"

def voxel():
    t = text("voxel")
    npts = {"spherical": int(re.search(r"spherical_scan.graph: \d+ scan\(s\), (\d+) points", t).group(1)),
            "campus": int(re.search(r"campus scan \(simulated\): \d+ scan, (\d+) points", t).group(1))}
    pat = re.compile(r"^(spherical|campus)\s+([\d.]+)\s+(\S+)\s+(\d+)\s+(\d+)\s+(\d+)\s+([\d.]+)x\s+([\d.]+)x"
                     r".*octomap (\d+) leaves, vantage (\d+) seen", re.M)
    found = pat.findall(t)
    if not found:
        raise ValueError("no result rows")
    for scan, res, rng, oct_, v1, v2, r1, r2, leaves, seen in found:
        inp = f"{scan} scan, {npts[scan]:,} points, {float(res):g} m voxels, range {rng if rng == 'none' else f'{float(rng):g} m'}"
        row("voxel", "3-state voxel integration", inp, f"{si(float(v2), 'pts/s')} (2 threads)",
            f"OctoMap insertPointCloud {si(float(oct_), 'pts/s')}", float(r2), GOAL_VOXEL, float(r2) >= 30,
            f"1 thread {float(r1):.2f}x; {int(leaves):,} OctoMap leaves, {int(seen):,} seen voxels")

def icp():
    t = text("icp")
    pairs = re.split(r"^(?=\S.*: target \d+ points, source \d+ points)", t, flags=re.M)[1:]
    meth = re.compile(r"^\s+(.+?)\s+([\d.]+) s wall\s+([\d.]+) s cpu\s+(\d+) it\s+([\d.]+) mm\s+([\d.]+) deg", re.M)
    if not pairs:
        raise ValueError("no pairs")
    for p in pairs:
        head = re.match(r"(.*): target (\d+) points, source (\d+) points", p)
        m = {name: (float(w), float(c), int(it), float(mm), float(deg)) for name, w, c, it, mm, deg in meth.findall(p)}
        v, pl = m["vantage align, 2 threads"], m["pcl::IterativeClosestPointWithNormals"]
        ratio = pl[0] / v[0]
        notes = (f"error {v[3]:.2f} mm / {v[4]:.4f} deg vs PCL's {pl[3]:.2f} mm / {pl[4]:.4f} deg; "
                 f"{v[2]} vs {pl[2]} iterations; CPU ratio {pl[1] / v[1]:.1f}x")
        if "vantage align, 1 thread" in m:
            notes += f"; 1 thread {pl[0] / m['vantage align, 1 thread'][0]:.1f}x"
        if "pcl::IterativeClosestPoint" in m:
            notes += f"; PCL point-to-point {m['pcl::IterativeClosestPoint'][0]:.2f} s, {m['pcl::IterativeClosestPoint'][3]:.1f} mm"
        row("icp", "pairwise ICP", f"simulated quad pair, {head.group(1)} ({int(head.group(2)) // 1000}k / {int(head.group(3)) // 1000}k points)",
            f"{secs(v[0])} (2 threads)", f"PCL IterativeClosestPointWithNormals {secs(pl[0])}", ratio, GOAL_ICP,
            ratio >= 25 and v[3] <= pl[3], notes)

def sim():
    b = gbench("sim")
    def find(prefix):
        return next(v for k, v in b.items() if k.startswith(prefix))
    single, par = find("single_serial"), find("packets_parallel")
    notes = f"per CPU-second: {si(par['rays_per_cpu_s'])} vs {si(single['rays_per_cpu_s'])}"
    ps = [v for k, v in b.items() if k.startswith("packets_serial")]
    if ps:
        notes += f"; packets on 1 thread {si(ps[0]['rays_per_s'], 'rays/s')}"
    row("sim", "simulated scanner", f"examples/campus, {int(single['triangles']):,} triangles, 946,800-ray scans",
        f"{si(par['rays_per_s'], 'rays/s')} (2 threads, whole scan)", f"rtcIntersect1, 1 thread {si(single['rays_per_s'], 'rays/s')}",
        par["rays_per_s"] / single["rays_per_s"], "≥ 20 M rays/s on 2 cores", par["rays_per_s"] >= 20e6, notes)

def nbv():
    t = text("nbv")
    m = re.search(r"tally (\S+): (\d+) frontier voxels, (\d+) candidates; on (\d+) targets: brute force ([\d.]+) s, "
                  r"fast ([\d.]+) s \(1 thread\) / ([\d.]+) s \((\d+) threads\): .*tallies (\w+); "
                  r"fast on all (\d+) targets: ([\d.]+) s", t)
    grid, front, cands, targets, brute, f1, f2, thr, same, _, t_all = m.groups()
    ratio = float(brute) / float(f2)
    row("nbv", "NBV tally", f"{grid} grid at 1 m, {int(targets)} targets x {int(cands):,} candidates",
        f"{secs(float(f2))} ({thr} threads)", f"brute force {secs(float(brute))}", ratio, "≥ 150x, identical tallies",
        ratio >= 150 and same == "identical",
        f"tallies {same}; 1 thread {float(brute) / float(f1):.0f}x; fast over all {int(front):,} frontier voxels {float(t_all):.2f} s")
    m = re.search(r"(\d+) candidates \(every ([\d.]+) m\).*decision \(frontier (\d+), tally to ([\d.]+) m, score\) "
                  r"([\d.]+) s on (\d+) threads \(([\d.]+) s of CPU\) -> best \(([-\d.]+), ([-\d.]+)\) gain (-?\d+)", t)
    c, step, front, rng, wall, thr, cpu, bx, by, gain = m.groups()
    row("nbv", "NBV campus decision", f"1 km x 1 km x 60 m at 1 m, 64 scans, {int(c):,} candidates every {step} m, range {rng} m",
        f"{float(wall):.2f} s ({thr} threads)", "—", None, "≤ 2 s", float(wall) <= 2,
        f"{float(cpu):.2f} s of CPU; frontier {int(front):,}; best ({bx}, {by}) gain {gain}")

def store():
    b = gbench("store")
    for i in range(2):
        ing, wr = b.get(f"VantageIngest/{i}/3/real_time"), b.get(f"PclPcdWrite/{i}/real_time")
        rd, prd = b.get(f"VantageRead/{i}/real_time"), b.get(f"PclPcdRead/{i}/real_time")
        if not (ing and wr and rd and prd):
            continue
        name = wr["label"]
        pcd_bpp = 16 / wr["compression"]
        share = ing["bytes_per_point"] / pcd_bpp
        inp = "courtyard, simulated 2 M points, xyz + intensity" if name == "courtyard" else f"{name} (real scan, xyz)"
        r = ing["items_per_second"] / wr["items_per_second"]
        row("store", "scan store ingest", inp, f"{si(ing['items_per_second'], 'pts/s')} (zstd 3, 2 threads)",
            f"PCL binary PCD write {si(wr['items_per_second'], 'pts/s')}", r, "≥ 1.2x at ≤ 50 % of PCD's bytes",
            r >= 1.2 and share <= 0.5, f"{ing['bytes_per_point']:.2f} bytes/point = {100 * share:.0f} % of PCD's {pcd_bpp:.1f}")
        r = rd["items_per_second"] / prd["items_per_second"]
        row("store", "scan store read", inp, si(rd["items_per_second"], "pts/s"),
            f"PCL PCD read {si(prd['items_per_second'], 'pts/s')}", r, "≥ 7x", r >= 7, "checksums verified")

def plan_views():
    b = gbench("plan_views")
    fast = next(v for k, v in b.items() if k.startswith("BM_PlanViews/rtree/1000/"))
    base = next(v for k, v in b.items() if k.startswith("BM_PlanViews/all_segments/1000/"))
    fw, bw = fast["real_time"] / 1e3, base["real_time"] / 1e3  # ms
    row("plan_views", "stage-1 planning", "generated campus (4,442 vertices), 1,000 samples", f"{secs(fw)} (2 threads)",
        f"same plan, every segment swept {secs(bw)}", bw / fw, "≤ 1 s on a real 20k-vertex OSM campus", None,
        f"goal's input is not in this benchmark (≤ 1 s here: {'yes' if fw <= 1 else 'no'}); CPU {fast['cpu_time'] / 1e3:.2f} s; "
        f"{int(fast['views'])} views, {fast['coverage_pct']:.1f} % coverage, both searches give the same views")
    vr, va = b["BM_Visibility/rtree"], b["BM_Visibility/all_segments"]
    row("plan_views", "exact visibility per candidate", "generated campus, 1,000 uniform candidates, 1 thread",
        f"{vr['real_time']:.3g} us (R-tree)", f"every segment {va['real_time']:.3g} us", va["real_time"] / vr["real_time"],
        "—", None, "part of stage-1 planning")

def tsdf():
    t = text("tsdf")
    head = re.search(r"campus: (\d+) scan\(s\) at ([\d.]+) deg, max range (\d+) m, (\d+) points; voxel ([\d.]+) m", t)
    ser = re.search(r"^serial reference\s+([\d.]+)\s+(\d+)", t, re.M)
    par = re.search(r"^parallel, 2 thread\(s\)\s+([\d.]+)\s+(\d+)\s+([\d.]+)x\s+(\S+)", t, re.M)
    mesh = re.search(r"mesh extraction \(2 threads\): ([\d.]+) s .*-> (\d+) triangles", t)
    scans, deg, rng, pts, vox = head.groups()
    row("tsdf", "TSDF merge", f"examples/campus, {scans} scan(s) at {float(deg):g} deg, {int(pts):,} points, {float(vox):g} m voxels",
        f"{si(float(par.group(2)), 'pts/s')} (2 threads)", f"serial reference {si(float(ser.group(2)), 'pts/s')}",
        float(ser.group(1)) / float(par.group(1)), "mission merge + mesh ≥ 3x faster than 13.7 s (quad), same mesh", None,
        f"identical volume: {par.group(4)}; mesh {float(mesh.group(1)):.2f} s, {int(mesh.group(2)):,} triangles; "
        "the goal is mission-level, not measured here")

def engine():
    b = gbench("engine")
    for shape in ("independent", "chain", "dag"):
        us = {k: b[f"{k}/{shape}/real_time"]["us/job"] for k in ("serial", "task_group", "engine", "engine_no_cpu")}
        over = us["engine"] - us["serial"]
        row("engine", "engine overhead per job", f"10,000 tiny jobs, {shape}, 2 threads",
            f"{us['engine']:.2f} us/job (CPU time kept)", f"raw tbb::task_group {us['task_group']:.3f} us/job",
            us["task_group"] / us["engine"], "≤ 2 us overhead per job, CPU time kept", over <= 2,
            f"overhead {over:.2f} us; without CPU time {us['engine_no_cpu']:.2f} us/job")

def roadmap():
    b = gbench("roadmap")
    q = b["BM_PathQuery/0"]
    us = q["real_time"]
    row("roadmap", "path query (A*)", f"generated campus roadmap, {int(q['roadmap_vertices']):,} vertices, pairs ≥ 300 m apart",
        f"{us:.3g} us", f"Dijkstra (the seed's) {us * q['dijkstra_ratio']:.3g} us", q["dijkstra_ratio"], "—", None,
        "Dijkstra's time is A*'s times the dijkstra_ratio counter, same queries, same run")

def wifi():
    b = gbench("wifi")
    idx, brute = b["BM_WifiMatch/0/0/real_time"], b["BM_WifiMatch/1/0/real_time"]
    dense = b["BM_WifiDenseScan/0/real_time"]
    ms = lambda e: 1e3 / e["items_per_second"]
    inp = f"UJIIndoorLoc, phone 13's queries against 15,421 rows, {int(idx['threads'])} threads"
    row("wifi", "WiFi fingerprint search", inp, f"{ms(idx):.3g} ms/query (inverted index)",
        f"brute-force reference {ms(brute):.3g} ms/query", ms(brute) / ms(idx), "—", None, "identical results (tested)")
    row("wifi", "WiFi fingerprint search", inp, f"{ms(idx):.3g} ms/query (inverted index)",
        f"dense float scan, 8 lanes (peer) {ms(dense):.3g} ms/query", ms(dense) / ms(idx), "—", None,
        f"region hit {idx['region_hit']:.3f} vs {dense['top1_region_hit']:.3f} (top 1)")

def topo_localization():
    b = gbench("topo_localization")
    pr = next(v for k, v in b.items() if k.startswith("BM_nearest_pruned"))
    br = next(v for k, v in b.items() if k.startswith("BM_nearest_brute_force"))
    row("topo_localization", "panorama k-NN (image localization)", f"examples/quad, {int(pr['references']):,} references, 1 thread",
        f"{pr['cpu_ms_per_query']:.3g} ms/query (CPU)", f"brute force, every shift {br['cpu_ms_per_query']:.3g} ms/query",
        br["cpu_ms_per_query"] / pr["cpu_ms_per_query"], "—", None,
        f"{pr['evaluations_per_query']:.0f} vs {br['evaluations_per_query']:.0f} references compared; same neighbours (tested)")

procs = {}
for name in benches:
    procs[name] = process(name)
    before = len(rows)
    try:
        if procs[name]["rc"] != 0:
            raise RuntimeError(f"exited with {procs[name]['rc']}")
        globals()[name]()
    except Exception as e:  # one benchmark's failure leaves the others' rows
        del rows[before:]
        tail = " ".join(text(name).strip().splitlines()[-2:])[-200:] if os.path.exists(os.path.join(logs, name + ".txt")) else ""
        row(name, name, "—", "—", "—", None, "—", None, f"not extracted: {type(e).__name__}: {e}; log: {tail}")
    for r in rows[before:]:
        r["peak_rss_mib"] = round(procs[name]["peak_rss_kib"] / 1024, 1) if procs[name]["peak_rss_kib"] else None

def fmt_ratio(r):
    return "—" if r is None else f"{r:.2g}x" if r < 1 else f"{r:.3g}x" if r < 10 else f"{r:.1f}x" if r < 100 else f"{r:.0f}x"

def fmt_met(m):
    return "—" if m is None else "**yes**" if m else "no"

cols = ["hot path", "input", "Vantage", "baseline (same process)", "ratio", "goal (issue 19)", "met", "peak RSS", "notes"]
lines = ["| " + " | ".join(cols) + " |", "|" + "|".join(["---"] * 4 + ["---:", "---", "---", "---:", "---"]) + "|"]
for r in rows:
    rss = f"{r['peak_rss_mib']:.0f} MiB" if r.get("peak_rss_mib") else "—"
    cells = [r["hot_path"], r["input"], r["vantage"], r["baseline"], fmt_ratio(r["ratio"]), r["goal"], fmt_met(r["met"]), rss, r["notes"]]
    lines.append("| " + " | ".join(c.replace("|", "/") for c in cells) + " |")
met = [r["met"] for r in rows if r["met"] is not None]
header = (f"bench/compare.sh ({mode}), {now} on {socket.gethostname()} ({os.cpu_count()} cpus), load average "
          f"{load_before} before, {load_after} after; benchmarks {total_s} s; goals met: {sum(met)} of {len(met)}")
footer = "Processes (wall s, peak RSS): " + ", ".join(
    f"{n}_bench {p['wall_s']:.1f} s {p['peak_rss_kib'] / 1024:.0f} MiB" if p["wall_s"] is not None and p["peak_rss_kib"] else f"{n}_bench ?"
    for n, p in procs.items())
differs = """What differs between the two sides (the ratio's fairness, issue 19's rule 3):
- voxel integration: OctoMap also updates occupancy probabilities and prunes its tree; Vantage keeps three states. "exact"
  (equal to the serial reference) is checked by test/mapping, not by this run.
- ICP: both register the same voxel centroids per level with the same schedule and thresholds; Vantage's time includes
  its downsampling, normals and k-d trees, PCL's its normals and trees.
- simulated scanner: the baseline only traces the rays; Vantage's figure is the whole scan (noise, grazing test, compaction).
- stage-1 planning: the baseline is the same planner with the rotational sweep fed every segment, not the R-tree's.
- engine: ratio = task_group / engine per job (below 1: the engine is slower); the goal is the overhead, engine minus serial.
- peak RSS is that of the benchmark's whole process, shared by all of its rows."""
md = "\n".join([header, "", *lines, "", footer, "", differs, ""])
open(os.path.join(out, "compare.md"), "w").write(md)
json.dump({"mode": mode, "date": now, "host": socket.gethostname(), "cpus": os.cpu_count(), "load_before": load_before,
           "load_after": load_after, "benchmarks_s": total_s, "rows": rows, "processes": procs},
          open(os.path.join(out, "compare.json"), "w"), indent=1, ensure_ascii=False)
print(md)
PY
echo "compare: wrote $out/compare.md and $out/compare.json" >&2
