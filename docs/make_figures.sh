#!/usr/bin/env bash
# Remakes the pictures and tables of docs/ with the catageo tool itself, on
# the bundled samples. Usage: bash docs/make_figures.sh [path/to/catageo]
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$top/build/tools/catageo}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
scenes="corridor_indoor_hyperbolic crossroads_outdoor_parabolic obstacles_indoor_parabolic obstacles_outdoor_hyperbolic"
for s in $scenes; do
  read -r start goal < <(python3 - "$top/data/scenes/$s.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print("%g,%g,0.7 %g,%g,0.7" % (j["start"][0], j["start"][1], j["goal"][0], j["goal"][1]))
PY
)
  px=$(printf '%s\n%s\n' "$start" "$goal" | "$bin" camera --calib "$top/data/scenes/$s.yaml" --stdin project | tail -2 | cut -d, -f4,5)
  s_px=$(echo "$px" | sed -n 1p); g_px=$(echo "$px" | sed -n 2p)
  "$bin" run "$top/data/scenes/$s.png" --calib "$top/data/scenes/$s.yaml" --start "$s_px" --goal "$g_px" \
    --outdir "$tmp/$s" --scale 60 -q
  for f in paths colour_distance clearance_riemannian clearance_euclidean potential_riemannian birdseye panorama; do
    cp "$tmp/$s/$f.png" "$top/docs/images/${s}_$f.png"
  done
  cp "$tmp/$s/mask.png" "$top/docs/images/${s}_mask.png"
  cp "$tmp/$s/report.json" "$tmp/$s.report.json"
done
python3 - "$tmp" $scenes > "$top/docs/comparison.md" <<'PY'
import json, sys
tmp, scenes = sys.argv[1], sys.argv[2:]
print("<!-- Made by docs/make_figures.sh from catageo run reports; do not edit. -->")
print("| sample | planner | length m | min clearance m | mean clearance m |")
print("|---|---|---|---|---|")
for s in scenes:
    r = json.load(open(f"{tmp}/{s}.report.json"))["frames"][0]
    c = r["comparison"]
    for k in ("riemannian", "euclidean"):
        name = f"Riemannian ({c['metric']})" if k == "riemannian" else "Euclidean"
        print(f"| {s} | {name} | {c['length_m'][k]:.3f} | {c['min_clearance_m'][k]:.3f} | {c['mean_clearance_m'][k]:.3f} |")
print()
print("| sample | free space s | Riemannian FM2 s | Euclidean FM2 s | pictures s | write s |")
print("|---|---|---|---|---|---|")
for s in scenes:
    t = json.load(open(f"{tmp}/{s}.report.json"))["frames"][0]["seconds"]
    print(f"| {s} | {t['freespace']:.3f} | {t['plan_riemannian']:.3f} | {t['plan_euclidean']:.3f} | {t['pictures']:.3f} | {t['write']:.3f} |")
PY
echo "wrote docs/images and docs/comparison.md" >&2
