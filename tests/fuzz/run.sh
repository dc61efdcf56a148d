#!/usr/bin/env bash
# Runs each libFuzzer target for a bounded time, starting from its
# committed corpus (read-only: new inputs go to a scratch folder), and
# fails on the first finding, printing its report and the input in base64.
#   tests/fuzz/run.sh BUILD_DIR [SECONDS_PER_TARGET]
set -euo pipefail
build=${1:?usage: run.sh BUILD_DIR [SECONDS_PER_TARGET]}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
status=0
for target in calibration mesh run_image; do
  work=$(mktemp -d)
  mkdir "$work/new"
  if "$build/tests/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=4096 \
       -print_final_stats=1 -artifact_prefix="$work/" "$work/new" "$here/corpus/$target" >"$work/log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log")
    took=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$work/log")
    new=$(find "$work/new" -type f | wc -l)
    echo "fuzz_$target: ran ${took:-?} s, $runs inputs, $new new in the corpus, no finding"
    rm -rf "$work"
  else
    echo "fuzz_$target: FINDING"
    grep -v '^#[0-9]' "$work/log" | tail -80
    for a in "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-*; do
      [ -e "$a" ] && echo "input $(basename "$a") (base64): $(base64 -w0 "$a")"
    done
    status=1
  fi
done
exit $status
