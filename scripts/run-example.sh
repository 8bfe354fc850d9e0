#!/usr/bin/env bash
# The main job on the bundled example site, with all of the set-up it needs: installs
# packages, builds (scripts/build.sh), then plans the initial views of examples/hallway
# and writes them to out/hallway/ (views.geojson, views.svg, summary.json).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VANTAGE_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh"
out="$root/out/hallway"
mkdir -p "$out"
"$build/cli/vantage" plan-views "$root/examples/hallway/site.geojson" --samples 200 --seed 1 \
  -o "$out/views.geojson" --svg "$out/views.svg" --json | tee "$out/summary.json"
echo "wrote $out/views.geojson, $out/views.svg and $out/summary.json" >&2
