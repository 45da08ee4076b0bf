#!/usr/bin/env bash
# The detection's verdict against the truth on every sim-dev scan, with both models (ICT-FaceKit
# with its expressions, the Surrey model with its six): 64 detections, each scored on the points
# the scanner saw (tools/eval/landmark_error.py against landmarks_material_snapped, the points the
# truth snapped onto the scan's edge left out), then a table of mean / worst point and verdict,
# and how often "sure" meant right (tools/eval/verdict_table.py).
# Usage: tools/eval-detect-verdict.sh [OUT] (default build/eval-detect-verdict)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/build/eval-detect-verdict}"
models="$out"
source "$here/tools/eval/detect_common.sh"
[ -d "$shared/data/sim-dev" ] || { echo "skipped: $shared/data/sim-dev not found"; exit 0; }
for s in ict-s001 ict-s002 ict-s003 sfm-s001 spacetime-s001; do
  for m in ict sfm; do
    for e in neutral joy sadness fear anger surprise disgust; do
      scan="$shared/data/sim-dev/$s/$e.ply"
      [ -f "$scan" ] || continue
      o="$out/$s-$e-$m"
      [ -f "$o.report.json" ] || "$fr" landmarks detect "$scan" --model "$models/$m.glb" --quiet -o "$o.json" --report "$o.report.json" >/dev/null || true
      [ -f "$o.err.json" ] || "$PY" "$here/tools/eval/landmark_error.py" "$o.json" "$shared/data/sim-dev/$s/gt/$e.landmarks.gt.json" --json > "$o.err.json"
    done
  done
done
"$PY" "$here/tools/eval/verdict_table.py" "$out" "$shared/data/sim-dev"
