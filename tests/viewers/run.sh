#!/usr/bin/env bash
# ctest entry point for the viewer checks: skips (exit 77) when an input or a tool is absent, and
# turns an expected failure into a pass, so that each checker is also shown to fail on a bad file.
#
# usage: tests/viewers/run.sh [--skip-if-missing PATH]... [--expect-fail] [--expect-text TEXT]... -- COMMAND ARGS...
#   --skip-if-missing PATH  exit 77 when PATH does not exist (shared reference data, node_modules)
#   --expect-fail           pass only when COMMAND exits 1 (the check's verdict "fail"); exit 0 or
#                           any other code (harness error, crash) is a test failure
#   --expect-text TEXT      with --expect-fail: the output must also contain TEXT (the right reason)
set -uo pipefail

expect_fail=false
texts=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --skip-if-missing)
      if [[ ! -e $2 ]]; then
        echo "SKIP: $2 not found (shared reference data or tests/viewers/node_modules: run tools/install-viewers.sh)"
        exit 77
      fi
      shift 2 ;;
    --expect-fail) expect_fail=true; shift ;;
    --expect-text) texts+=("$2"); shift 2 ;;
    --) shift; break ;;
    *) echo "run.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ $# -gt 0 ]] || { echo "run.sh: no command given" >&2; exit 2; }
if ! command -v "$1" >/dev/null; then
  echo "SKIP: $1 not found (run tools/install-viewers.sh)"
  exit 77
fi

output=$("$@")
rc=$?
printf '%s\n' "$output"
[[ $rc -eq 77 ]] && exit 77
if ! $expect_fail; then
  exit "$rc"
fi
if [[ $rc -eq 0 ]]; then
  echo "FAIL: the check passed, but this file is defective and the check must reject it"
  exit 1
fi
if [[ $rc -ne 1 ]]; then
  echo "FAIL: the check exited $rc (a harness error), not 1 (a verdict on the file)"
  exit 1
fi
for text in "${texts[@]}"; do
  if [[ $output != *"$text"* ]]; then
    echo "FAIL: the check failed, but not for the expected reason: output lacks '$text'"
    exit 1
  fi
done
echo "OK: the check rejected the defective file as expected"
exit 0
