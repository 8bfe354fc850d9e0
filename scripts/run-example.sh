#!/usr/bin/env bash
# The main job on the bundled example site, with all of the set-up it needs: installs
# packages and builds (scripts/build.sh), then runs the whole mission on examples/quad
# with the simulated robot: stage 1 (initial views from the 2-D map, their tour, drive,
# scan, register, integrate), stage 2 (next-best views from the voxel model), the final
# pose graph, the merged mesh and cloud, and the comparison with stage 1 alone and with
# the seed's method. Writes out/<site>/ afresh: site.vantage, voxels.vdb, model.ply,
# cloud.ply, summary.json, report.html (open it in a browser) and nbv/step-NN.png.
# SITE=examples/campus or SITE=examples/hallway picks another site; extra arguments go
# to `vantage mission` (e.g. --max-views 80, --inject block=2).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_BUILD_DIR:-$root/build}"
site="${SITE:-examples/quad}"
"$root/scripts/build.sh"
out="$root/out/$(basename "$site")"
rm -rf "$out"  # the script's own output folder: each run starts a new mission
mkdir -p "$(dirname "$out")"
cd "$root"  # the report names the site as given
"$build/cli/vantage" mission "$site" -o "$out" --compare-baseline "$@"
echo "open $out/report.html" >&2
