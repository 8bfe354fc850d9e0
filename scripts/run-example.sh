#!/usr/bin/env bash
# The main job on the bundled example site, with all of the set-up it needs: installs
# packages and builds (scripts/build.sh), then runs stage 1 of the mission on
# examples/campus: plans the initial views from the 2-D map and orders them as a tour
# along the generalized-Voronoi roadmap. Writes out/campus/: views.geojson, views.svg,
# tour.geojson, tour.svg, roadmap.svg, views.json and tour.json (the --json summaries).
# Set SITE=examples/hallway for the seed's hallway test region.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_BUILD_DIR:-$root/build}"
site="${SITE:-examples/campus}"
"$root/scripts/build.sh"
out="$root/out/$(basename "$site")"
mkdir -p "$out"
vantage="$build/cli/vantage"
"$vantage" plan-views "$root/$site/site.geojson" --samples 1000 --seed 1 \
  -o "$out/views.geojson" --svg "$out/views.svg" --json > "$out/views.json"
"$vantage" tour "$root/$site/site.geojson" "$out/views.geojson" \
  -o "$out/tour.geojson" --svg "$out/tour.svg" --roadmap-svg "$out/roadmap.svg" --json \
  > "$out/tour.json"
echo "wrote $out: views.geojson views.svg tour.geojson tour.svg roadmap.svg views.json tour.json" >&2
