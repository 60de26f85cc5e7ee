#!/usr/bin/env bash
# Installs what the real-client checks in tests/viewers need, only when it is missing:
#   npm:    `npm ci --ignore-scripts` in tests/viewers (pinned by package-lock.json; no install script
#           runs and no browser is downloaded: puppeteer-core drives Debian's /usr/bin/chromium).
# Re-running is fast: one dpkg-query, and npm is skipped while node_modules matches package-lock.json.
#
# usage: tools/install-viewers.sh
set -euo pipefail
cd "$(dirname "$0")/.."
viewers=tests/viewers

case ${1:-} in
  --npm-only | "") ;;
  *) echo "usage: tools/install-viewers.sh [--npm-only]" >&2; exit 2 ;;
esac
# Debian packages (chromium, view3dscene, xvfb, ...) are in the one list .ci/debian-packages.txt,
# installed by tools/install-deps.sh before this runs.

{
  command -v npm >/dev/null || { echo "error: npm not found: install Node.js 18+ with npm (Debian: apt-get install nodejs npm)" >&2; exit 1; }
  node_major=$(node -p 'process.versions.node.split(".")[0]')
  if [[ $node_major -lt 18 ]]; then
    echo "error: node $(node --version) is too old for puppeteer-core 24 (needs >= 18)" >&2
    exit 1
  fi
  stamp=$viewers/node_modules/.station-lock.sha256
  want=$(sha256sum "$viewers/package-lock.json" | cut -d' ' -f1)
  if [[ -f $stamp && $(cat "$stamp") == "$want" ]]; then
    echo "install-viewers: $viewers/node_modules is up to date"
  else
    echo "install-viewers: npm ci --ignore-scripts in $viewers"
    # --ignore-scripts: no package may fetch anything at install time (only the npm registry is reachable).
    (cd "$viewers" && npm ci --ignore-scripts --no-audit --no-fund)
    echo "$want" >"$stamp"
  fi
}
