#!/usr/bin/env bash
# Automatic landmarks on the sim-dev scans, scored against gt/<expr>.landmarks.gt.json
# (landmarks_material_snapped). ict-* subjects use ICT-FaceKit's model with its expressions, sfm-* the Surrey Face
# Model with its six expressions. Usage: tools/eval-detect-sim-dev.sh [OUT] (default build/eval-detect)
set -euo pipefail
cd "$(dirname "$0")/.."
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/build/eval-detect}"
shared="$here/../shared"
fr="$here/build/facerig"
source "$here/tools/eval/python.sh"
mkdir -p "$out"
[ -f "$out/ict.glb" ] || "$fr" model import --ict "$shared/data/ict" --expressions "$shared/data/ict/expressions" --max-modes 100 --quiet -o "$out/ict.glb" >/dev/null
[ -f "$out/sfm.glb" ] || "$fr" model import --sfm "$shared/data/sfm/sfm_shape_3448.bin" \
  --expressions "$shared/data/sfm/expression_blendshapes_3448.bin" --max-modes 100 --quiet -o "$out/sfm.glb" >/dev/null
echo "| subject | expression | mean mm | p95 mm | worst point | ms |"
echo "|---|---|---|---|---|---|"
for s in ict-s001 ict-s002 sfm-s001; do
  m="${s%%-*}"
  for e in neutral joy sadness fear anger surprise disgust; do
    "$fr" landmarks detect "$shared/data/sim-dev/$s/$e.ply" --model "$out/$m.glb" --quiet \
      -o "$out/$s-$e.json" --report "$out/$s-$e.report.json" >/dev/null
    "$PY" - "$s" "$e" "$out/$s-$e.json" "$shared/data/sim-dev/$s/gt/$e.landmarks.gt.json" "$out/$s-$e.report.json" <<'PY'
import json, subprocess, sys
s, e, det, gt, rep = sys.argv[1:6]
r = json.loads(subprocess.check_output([sys.executable, 'tools/eval/landmark_error.py', det, gt, '--json']))
ms = json.load(open(rep))['ms']
print(f"| {s} | {e} | {r['mean']:.2f} | {r['p95']:.2f} | {r['worst']} ({r['max']:.1f}) | {ms:.0f} |")
PY
  done
done

# Per point over the 21 scans: mean and 95th percentile (mm).
echo
echo "| point | mean mm | p95 mm | worst (scan) |"
echo "|---|---|---|---|"
"$PY" - "$out" "$shared/data/sim-dev" <<'PY'
import json, sys
import numpy as np
out, sim = sys.argv[1:3]
errs, where = {}, {}
for s in ['ict-s001', 'ict-s002', 'sfm-s001']:
    for e in ['neutral', 'joy', 'sadness', 'fear', 'anger', 'surprise', 'disgust']:
        det = json.load(open(f'{out}/{s}-{e}.json'))['landmarks']
        gt = json.load(open(f'{sim}/{s}/gt/{e}.landmarks.gt.json'))['landmarks_material_snapped']
        for n in gt:
            errs.setdefault(n, []).append(float(np.linalg.norm(np.subtract(det[n], gt[n]))))
            where.setdefault(n, []).append(f'{s} {e}')
for n, d in errs.items():
    d = np.array(d)
    print(f"| {n} | {d.mean():.2f} | {np.percentile(d, 95):.2f} | {d.max():.1f} ({where[n][int(d.argmax())]}) |")
PY

# Robustness: each neutral turned up to 30 degrees (tools/eval/rotate_scan.py: yaw about the
# camera's up axis, pitch about its x axis, roll about its view axis), and with a hole of 15 mm
# radius punched at a landmark (a true point left off the scan snaps to the scan, as in sim-dev).
echo
echo "| subject | turned | mean mm | p95 mm | worst point | ms |"
echo "|---|---|---|---|---|---|"
for s in ict-s001 ict-s002 sfm-s001; do
  m="${s%%-*}"
  src="$shared/data/sim-dev/$s"
  mkdir -p "$out/turned/$s"
  while read -r tag args; do
    # shellcheck disable=SC2086
    "$PY" tools/eval/rotate_scan.py "$src/neutral.ply" "$src/gt/neutral.landmarks.gt.json" \
      "$out/turned/$s/$tag.ply" "$out/turned/$s/$tag.gt.json" $args
    "$fr" landmarks detect "$out/turned/$s/$tag.ply" --model "$out/$m.glb" --quiet \
      -o "$out/turned/$s/$tag.json" --report "$out/turned/$s/$tag.report.json" >/dev/null
    "$PY" - "$s" "$tag" "$out/turned/$s/$tag.json" "$out/turned/$s/$tag.gt.json" "$out/turned/$s/$tag.report.json" <<'PY'
import json, subprocess, sys
s, tag, det, gt, rep = sys.argv[1:6]
r = json.loads(subprocess.check_output([sys.executable, 'tools/eval/landmark_error.py', det, gt, '--json']))
ms = json.load(open(rep))['ms']
print(f"| {s} | {tag} | {r['mean']:.2f} | {r['p95']:.2f} | {r['worst']} ({r['max']:.1f}) | {ms:.0f} |")
PY
  done <<'TURNS'
yaw+30 --yaw 30
yaw-30 --yaw -30
pitch+30 --pitch 30
pitch-30 --pitch -30
roll+30 --roll 30
yaw+20,pitch+20,roll+10 --yaw 20 --pitch 20 --roll 10
yaw+30,hole-cheek_l --yaw 30 --hole cheek_l:15
hole-nose_tip,hole-brow_mid_r --hole nose_tip:15 --hole brow_mid_r:15
TURNS
done
