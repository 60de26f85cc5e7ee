#!/usr/bin/env bash
# `make demo` until the whole capture-to-avatar pipeline exists: it runs the most complete things that work
# today, end to end, and says so: the simulated booth capturing the built-in visitor, and the generic
# structured H-Anim body exported as animated .wrl / .x3d / .glb.
set -euo pipefail
build=$1
root=$(cd "$(dirname "$0")/.." && pwd)
station="$build/station/station"
out=${DEMO_OUT:-$root/out/demo}
data=${STATION_DATA_DIR:-$root/../shared/data}
echo "station demo: capture, fusion and fitting are not built yet; this demo shows what works today."
"$station" version
rm -rf "$out"
mkdir -p "$out"
echo
echo "1. The simulated booth captures the built-in visitor (config/sim-preview.yaml):"
"$station" --log-level warn sim-preview --config "$root/config/sim-preview.yaml" --out "$out/sim-preview"
echo "   depth frames (false colour), photos and ground truth: $out/sim-preview/"
echo
echo "2. The generic structured H-Anim body, animated with the built-in walk, in every export format:"
"$station" --log-level warn generic --out "$out/generic" --previews
echo
body="$data/bodies/makehuman/base_body_only.obj"
if [[ -f $body ]]; then
  echo "3. A third-party body file, as 'station info' sees it:"
  "$station" info "$body"
else
  echo "(reference data not found at $data; set STATION_DATA_DIR to see 'station info' on a MakeHuman body)"
fi
echo
echo "Open $out/generic/generic_body_v1.x3d or .glb in any H-Anim/glTF viewer to watch it walk."
