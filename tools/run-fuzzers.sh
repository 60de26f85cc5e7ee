#!/usr/bin/env bash
# Runs every fuzz_* binary in $1/tests/fuzz for $2 seconds each, starting from tests/data/fuzz/<reader>/.
# Fails if any target finds a crash; crashers are left in $1/crashes/.
set -euo pipefail
build=$1
seconds=${2:-60}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$build/crashes"
status=0
for bin in "$build"/tests/fuzz/fuzz_*; do
  [[ -x $bin ]] || continue
  name=$(basename "$bin")
  reader=${name#fuzz_}
  corpus="$build/corpus/$reader"
  mkdir -p "$corpus"
  seeds="$root/tests/data/fuzz/$reader"
  [[ -d $seeds ]] && cp -n "$seeds"/* "$corpus"/ 2>/dev/null || true
  echo "== $name for ${seconds}s"
  if ! "$bin" "$corpus" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 \
      -artifact_prefix="$build/crashes/$name-" -print_final_stats=1 2>"$build/$name.log"; then
    echo "FAILED: $name found a crash; see $build/$name.log and $build/crashes/" >&2
    tail -30 "$build/$name.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/$name.log" | tr '\n' ' '
    echo
  fi
done
exit $status
