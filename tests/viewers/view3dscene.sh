#!/usr/bin/env bash
# Opens FILE (.x3d or .wrl) in Castle Game Engine's view3dscene (Debian) under Xvfb, takes a
# screenshot at two animation times (OUT.png and OUT_t2.png) and checks that the first is not one
# flat colour and that view3dscene reported no error. Prints one JSON line;
# exit 0 pass, 1 fail, 2 harness error, 77 skip (view3dscene, xvfb-run or node missing).
#
# usage: tests/viewers/view3dscene.sh FILE OUT.png [--require-motion]
#   --require-motion   also fail when the two screenshots are the same (the animation did not play)
# env:  VIEW3DSCENE_TIMES  the two times in seconds (default "0.5 1.0")
#       VIEWER_TIMEOUT_S   budget for view3dscene in seconds (default 60)
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)

# JSON string escaping for the few texts printed here (backslash, quote, control characters).
json_string() {
  local s=$1
  s=${s//\\/\\\\}
  s=${s//\"/\\\"}
  s=${s//$'\t'/ }
  s=${s//$'\r'/}
  s=${s//$'\n'/\\n}
  printf '"%s"' "$s"
}
json_skip() { printf '{"check":"view3dscene","ok":null,"skipped":true,"reason":%s}\n' "$(json_string "$1")"; exit 77; }
json_error() { printf '{"check":"view3dscene","ok":false,"error":%s}\n' "$(json_string "$1")"; exit 2; }

[[ $# -ge 2 ]] || json_error "usage: view3dscene.sh FILE OUT.png [--require-motion]"
file=$1
out=$2
shift 2
require_motion=()
for arg in "$@"; do
  case $arg in
    --require-motion) require_motion=(--require-motion) ;;
    *) json_error "unknown option $arg" ;;
  esac
done
command -v view3dscene >/dev/null || json_skip "view3dscene not found (run tools/install-viewers.sh)"
command -v xvfb-run >/dev/null || json_skip "xvfb-run not found (run tools/install-viewers.sh)"
command -v node >/dev/null || json_skip "node not found (run tools/install-viewers.sh)"
[[ -s $file ]] || json_error "$file does not exist or is empty"

read -r time1 time2 <<<"${VIEW3DSCENE_TIMES:-0.5 1.0}"
timeout_s=${VIEWER_TIMEOUT_S:-60}
out2="${out%.png}_t2.png"
mkdir -p "$(dirname "$out")"
rm -f "$out" "$out2"

# Keep view3dscene's settings and caches out of the user's home.
scratch=$(mktemp -d "${TMPDIR:-/tmp}/station-view3dscene-XXXXXX")
trap 'rm -rf "$scratch"' EXIT
export HOME=$scratch XDG_CONFIG_HOME=$scratch/config XDG_CACHE_HOME=$scratch/cache

timeout -k 5 "$timeout_s" xvfb-run -a -s "-screen 0 800x600x24" \
  view3dscene "$file" --geometry 600x600 --screenshot "$time1" "$out" --screenshot "$time2" "$out2" \
  >"$scratch/stdout" 2>"$scratch/stderr"
rc=$?
node "$here/lib/view3dscene_report.mjs" "$file" "$out" "$out2" "$scratch/stderr" "$rc" "$time1" "$time2" \
  "${require_motion[@]}"
