#!/usr/bin/env bash
# `make demo` until the whole pipeline exists: it runs the most complete thing that works today
# (the foundation: mesh reading, unit detection, closedness) and says so.
set -euo pipefail
build=$1
station="$build/station/station"
data=${STATION_DATA_DIR:-$(cd "$(dirname "$0")/.." && pwd)/../shared/data}
echo "station demo: the capture-to-avatar pipeline is not built yet; this demo shows the foundation."
"$station" version
body="$data/bodies/makehuman/base_body_only.obj"
if [[ -f $body ]]; then
  "$station" info "$body"
else
  echo "(reference data not found at $data; set STATION_DATA_DIR to see 'station info' on a MakeHuman body)"
fi
