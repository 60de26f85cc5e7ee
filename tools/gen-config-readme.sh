#!/usr/bin/env bash
# Regenerates config/README.md: the hand-written introduction (config/README.intro.md) followed by the table
# of every key the station understands (`station config-keys`). Run after adding or changing a key;
# tests/station (ConfigReadme) fails when a key is missing from config/README.md.
set -euo pipefail
station=${1:-build/release/station/station}
here=$(cd "$(dirname "$0")/.." && pwd)
{
  cat "$here/config/README.intro.md"
  echo
  "$station" config-keys
} > "$here/config/README.md"
echo "wrote $here/config/README.md"
