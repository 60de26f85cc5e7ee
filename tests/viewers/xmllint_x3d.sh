#!/usr/bin/env bash
# Validates FILE.x3d against the X3D 4.0 XML Schema with xmllint (offline: --nonet). Prints one JSON
# line; exit 0 valid, 1 invalid, 2 harness error, 77 skip (xmllint or the schema missing).
# The schema is the first of: $STATION_X3D_XSD; $STATION_DATA_DIR/../reference/x3d-schema/x3d-4.0.xsd;
# <repo>/../shared/reference/x3d-schema/x3d-4.0.xsd.
# The schema does not check DEF-before-USE or skin semantics: the X_ITE and view3dscene checks do.
#
# usage: tests/viewers/xmllint_x3d.sh FILE.x3d
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)

# JSON string escaping for the few texts we print (backslash, quote, control characters).
json_string() {
  local s=$1
  s=${s//\\/\\\\}
  s=${s//\"/\\\"}
  s=${s//$'\t'/ }
  s=${s//$'\r'/}
  s=${s//$'\n'/\\n}
  printf '"%s"' "$s"
}
json_skip() { printf '{"check":"xmllint_x3d","ok":null,"skipped":true,"reason":%s}\n' "$(json_string "$1")"; exit 77; }
json_error() { printf '{"check":"xmllint_x3d","ok":false,"error":%s}\n' "$(json_string "$1")"; exit 2; }

[[ $# -eq 1 ]] || json_error "usage: xmllint_x3d.sh FILE.x3d"
file=$1
command -v xmllint >/dev/null || json_skip "xmllint not found (Debian package libxml2-utils; run tools/install-viewers.sh)"
[[ -s $file ]] || json_error "$file does not exist or is empty"

if [[ -n ${STATION_X3D_XSD:-} ]]; then
  xsd=$STATION_X3D_XSD
elif [[ -n ${STATION_DATA_DIR:-} ]]; then
  xsd=$STATION_DATA_DIR/../reference/x3d-schema/x3d-4.0.xsd
else
  xsd=$here/../../../shared/reference/x3d-schema/x3d-4.0.xsd
fi
[[ -f $xsd ]] || json_skip "X3D 4.0 schema not found at $xsd (put ../shared beside the repo or set STATION_X3D_XSD)"
xsd=$(cd "$(dirname "$xsd")" && pwd)/$(basename "$xsd")

messages=$(timeout -k 5 "${VIEWER_TIMEOUT_S:-60}" xmllint --noout --nonet --schema "$xsd" "$file" 2>&1)
rc=$?
# xmllint prints "<file> validates" on success; keep only the problems, at most 50 lines.
problems=$(grep -v ' validates$' <<<"$messages" | head -n 50)
count=$(grep -c -v ' validates$' <<<"$messages" || true)
[[ -n $messages ]] || count=0
ok=true
[[ $rc -eq 0 ]] || ok=false
printf '{"check":"xmllint_x3d","file":%s,"schema":%s,"ok":%s,"xmllintExitCode":%d,"problemLines":%d,"problems":%s}\n' \
  "$(json_string "$file")" "$(json_string "$xsd")" "$ok" "$rc" "$count" "$(json_string "$problems")"
case $rc in
  0) exit 0 ;;
  3 | 4) exit 1 ;;  # 3: validation error, 4: schema validation error
  124) exit 2 ;;    # timed out
  *) exit 1 ;;      # 1: parse error in the file and other failures of the document itself
esac
