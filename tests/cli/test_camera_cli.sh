#!/usr/bin/env bash
# catageo camera from the command line: summaries, CSV, JSON, stdin, errors.
# The expected numbers are the model's analytic values, not earlier output.
set -euo pipefail
bin=$1 data=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The summary names the mirror and the horizon radius fx / xi = 224 px.
out=$("$bin" camera --calib "$data/hyperbolic.yaml")
grep -q "hyperbolic" <<<"$out" || fail "summary lacks the mirror type"
grep -q "horizon       224 px" <<<"$out" || fail "horizon radius: $out"

# The principal point lifts to (0, 0, 1); the ray (1, 0, 0) projects to
# the horizon at cx + 224.
out=$("$bin" camera --calib "$data/hyperbolic.yaml" --lift 399.5,299.5)
[ "$(sed -n 2p <<<"$out")" = "399.5,299.5,0,0,1,1" ] || fail "lift: $out"
out=$("$bin" camera --calib "$data/hyperbolic.yaml" --project 1,0,0)
[ "$(sed -n 2p <<<"$out")" = "1,0,0,623.5,299.5,1" ] || fail "project: $out"

# CSV on stdin, a header line allowed; a point behind the mirror is invalid.
out=$(printf 'X,Y,Z\n1,0,0\n0,0,-1\n' | "$bin" camera --calib "$data/hyperbolic.yaml" --stdin project)
[ "$(sed -n 3p <<<"$out")" = "0,0,-1,nan,nan,0" ] || fail "stdin project: $out"

# JSON is valid and carries the lifted point.
"$bin" camera --calib "$data/kalibr_camchain.yaml" --camera cam0 --lift 367.53,247.71 --json >"$tmp/j.json"
python3 -c "
import json,sys
j=json.load(open('$tmp/j.json'))
assert j['camera']['format']=='kalibr', j
s=j['lift'][0]['sphere']
assert abs(s[2]-1)<1e-12 and abs(s[0])<1e-12, s
"

# Conversion to the project's format, and refusal to overwrite.
"$bin" camera --calib "$data/omnidir.yaml" --write-calib "$tmp/c.yaml" -q
grep -q "model: unified" "$tmp/c.yaml" || fail "written calibration"
if "$bin" camera --calib "$data/omnidir.yaml" --write-calib "$tmp/c.yaml" 2>"$tmp/err"; then fail "overwrote"; fi
grep -q "overwrite" "$tmp/err" || fail "overwrite message"

# Errors: exit codes and one message naming the file and field.
set +e
"$bin" camera --calib "$data/bad/negative_xi.yaml" 2>"$tmp/err"; rc=$?
set -e
[ $rc -eq 65 ] || fail "bad data exit code $rc"
grep -q "negative_xi.yaml: field 'xi'" "$tmp/err" || fail "message: $(cat "$tmp/err")"
set +e
"$bin" camera --calib "$data/hyperbolic.yaml" --lift 1,2,3 2>/dev/null; rc=$?
"$bin" camera --calib "$tmp/none.yaml" 2>/dev/null; rc2=$?
set -e
[ $rc -eq 64 ] || fail "usage exit code $rc"
[ $rc2 -eq 66 ] || fail "missing calibration exit code $rc2"
echo "cli camera: all checks passed"
