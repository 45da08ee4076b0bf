#!/usr/bin/env bash
# Automatic landmarks on the real scans of ../shared/data/scans, with both shared models:
# flame-scan (metres) scored against its 51 given landmarks (iBUG 18-68, against the fitted
# model's snapped iBUG points in the report), and Lee Perry-Smith's head (arbitrary units,
# --units auto). Renders from the front and three-quarter: OUT/<scan>-<model>[-34].png.
# Usage: tools/eval-detect-real.sh [OUT]  (default build/eval-detect/real)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/build/eval-detect/real}"
models="$here/build/eval-detect"
source "$here/tools/eval/detect_common.sh"
mkdir -p "$out"
flame="$shared/data/scans/flame-scan"
lps="$shared/data/scans/lee-perry-smith/LeePerrySmith.glb"
for m in ict sfm; do
  "$fr" landmarks detect "$flame/scan.obj" --units m --model "$models/$m.glb" --quiet \
    -o "$out/flame-$m.json" --report "$out/flame-$m.report.json" >/dev/null || [ $? = 3 ]  # 3: not sure, written all the same
  "$fr" landmarks detect "$lps" --units auto --model "$models/$m.glb" --quiet \
    -o "$out/lps-$m.json" --report "$out/lps-$m.report.json" >/dev/null || [ $? = 3 ]
  for scan in flame lps; do
    mesh="$flame/scan.obj"
    [ "$scan" = lps ] && mesh="$lps"
    "$fr" render "$mesh" --landmarks "$out/$scan-$m.json" -o "$out/$scan-$m.png" --quiet >/dev/null
    "$fr" render "$mesh" --landmarks "$out/$scan-$m.json" --view three-quarter -o "$out/$scan-$m-34.png" --quiet >/dev/null
  done
  "$PY" - "$m" "$flame/scan_lmks_51.txt" "$out/flame-$m.report.json" "$out/lps-$m.report.json" <<'PY'
import json, sys
import numpy as np
m, given, rep, lps = sys.argv[1:5]
gt = {}
for line in open(given):
    if not line.startswith('#'):
        w = line.split()
        gt[int(w[0])] = np.array([float(x) for x in w[1:]])
ibug = json.load(open(rep))['ibug68']
d = {k: 1000 * np.linalg.norm(np.array(ibug[str(k)]) - p) for k, p in gt.items()}  # m -> mm
def part(lo, hi):
    return np.mean([v for k, v in d.items() if lo <= k <= hi])
all_d = np.array(list(d.values()))
print(f"flame-scan, {m}: 51 given points {all_d.mean():.2f} mm mean, p95 {np.percentile(all_d, 95):.2f}; "
      f"brows {part(18, 27):.1f}, nose {part(28, 36):.1f}, eyes {part(37, 48):.1f}, mouth {part(49, 68):.1f}")
print(f"Lee Perry-Smith, {m}: size found {json.load(open(lps))['pose']['scale']:.4f} scan units per mm")
PY
done
