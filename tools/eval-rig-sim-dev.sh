#!/usr/bin/env bash
# Builds a rig of every sim-dev subject and scores it: each shape against ground truth with
# the project's scorer (../shared/tools/eval/eval_rig.py, mean / p95 mm per expression) and the
# head motion removed against gt/truth.json (tools/eval/rig_motion.py).
# Usage: tools/eval-rig-sim-dev.sh [OUT_DIR] [subject ...]   (default: the ict-/sfm- subjects)
# FACERIG_BUILD_ARGS adds options to `facerig build` (e.g. --trust-landmarks).
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=../shared
OUT=${1:-build/eval-rig-sim-dev}
shift || true
[ -d "$SHARED/data/sim-dev" ] || { echo "skipped: $SHARED/data/sim-dev not found"; exit 0; }
. tools/eval/python.sh  # PY: python3 with numpy, scipy, PIL
subjects=("$@")
if ((${#subjects[@]} == 0)); then
  for d in "$SHARED"/data/sim-dev/*/; do
    [ -f "$d/subject.json" ] && [ -d "$d/gt" ] && subjects+=("$(basename "$d")")
  done
fi
mkdir -p "$OUT"
for s in "${subjects[@]}"; do
  build/facerig build --quiet ${FACERIG_BUILD_ARGS:-} "$SHARED/data/sim-dev/$s" -o "$OUT/$s.glb" --report "$OUT/$s.report.json" >/dev/null
  $PY "$SHARED/tools/eval/eval_rig.py" "$SHARED/data/sim-dev/$s" "$OUT/$s.glb" > "$OUT/$s.eval.json"
  $PY tools/eval/rig_motion.py "$SHARED/data/sim-dev/$s" "$OUT/$s.report.json" "$OUT/$s.glb" > "$OUT/$s.motion.json"
done
$PY - "$OUT" "${subjects[@]}" <<'PY'
import json, sys
out, subs = sys.argv[1], sys.argv[2:]
err_m, err_p, mot = [], [], []
for s in subs:
    ev = json.load(open(f"{out}/{s}.eval.json")); mo = json.load(open(f"{out}/{s}.motion.json"))
    rep = json.load(open(f"{out}/{s}.report.json"))
    print(f"{s}  (rig neutral to true surface: mean {ev['neutral_to_gt_mm']['mean']:.3f} mm; build {rep['ms']:.0f} ms)")
    print(f"  {'shape':10s} {'error mean':>10s} {'p95':>6s} {'true mean':>9s} {'p95':>6s} | {'head rot':>8s} {'found':>6s} {'rot err':>7s} {'motion err mean':>15s} {'max':>6s}")
    for name, e in ev["shapes"].items():
        if not isinstance(e, dict): print(f"  {name:10s} {e}"); continue
        m = mo.get(name, {})
        err_m.append(e["error"]["mean"]); err_p.append(e["error"]["p95"]); mot.append(m.get("vertex_mean_mm", float("nan")))
        print(f"  {name:10s} {e['error']['mean']:10.3f} {e['error']['p95']:6.3f} {e['true_size']['mean']:9.3f} {e['true_size']['p95']:6.3f} |"
              f" {m.get('true_deg', 0):7.2f}° {m.get('recovered_deg', 0):5.2f}° {m.get('rotation_error_deg', 0):6.2f}° {m.get('vertex_mean_mm', 0):12.3f} mm {m.get('vertex_max_mm', 0):6.3f}")
n = len(err_m)
if n:
    print(f"average over {n} shapes: error mean {sum(err_m)/n:.3f} mm, p95 {sum(err_p)/n:.3f} mm; head motion error {sum(mot)/n:.3f} mm")
PY
