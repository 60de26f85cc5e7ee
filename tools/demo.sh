#!/usr/bin/env bash
# `make demo`: one whole session on the embedded demo config (config/demo.yaml: a simulated booth with the
# built-in visitor, no data files needed): capture, fusion, photo-cloning, refinement, post-processing,
# export and report. Prints where the avatar, the report and the viewer page are.
set -euo pipefail
build=$1
root=$(cd "$(dirname "$0")/.." && pwd)
station="$build/station/station"
out=${DEMO_OUT:-$root/out/demo}
rm -rf "$out"
mkdir -p "$out"
"$station" version
start=$(date +%s.%N)
"$station" --log-level warn run --sessions "$out/sessions" --events plain | tee "$out/run.txt"
end=$(date +%s.%N)
id=$(sed -n 's/^session \([0-9a-f-]*\):.*/\1/p' "$out/run.txt" | head -1)
echo "demo session $id finished in $(awk "BEGIN{printf \"%.1f\", $end - $start}") s"
echo "Open $out/sessions/$id/report.html in a browser (self-contained: renders, measurements, 3D viewer)."
