#!/usr/bin/env bash
# The main job on the bundled example site, with all of the set-up it needs: installs
# packages and builds (scripts/build.sh), then runs stage 1 of the mission on
# examples/quad: plans the initial views from the 2-D map and orders them as a tour
# along the generalized-Voronoi roadmap. Writes out/<site>/: views.geojson, views.svg,
# tour.geojson, tour.svg, roadmap.svg, views.json and tour.json (the --json summaries).
# SITE=examples/campus runs it on the 368-building campus, SITE=examples/hallway on the
# seed's hallway test region.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_BUILD_DIR:-$root/build}"
site="${SITE:-examples/quad}"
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
