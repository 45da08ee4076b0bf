#!/usr/bin/env bash
# Automatic landmarks on the sim-dev scans, scored against gt/<expr>.landmarks.gt.json
# (landmarks_material_snapped). ict-* subjects use ICT-FaceKit's model with its expressions, sfm-* the Surrey Face
# Model with its six expressions. Usage: tools/eval-detect-sim-dev.sh [OUT] (default build/eval-detect)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/build/eval-detect}"
models="$out"
source "$here/tools/eval/detect_common.sh"
echo "| subject | expression | mean mm | p95 mm | worst point | ms |"
echo "|---|---|---|---|---|---|"
for s in ict-s001 ict-s002 sfm-s001; do
  m="${s%%-*}"
  for e in neutral joy sadness fear anger surprise disgust; do
    detect_row "$s" "$e" "$shared/data/sim-dev/$s/$e.ply" "$out/$m.glb" "$shared/data/sim-dev/$s/gt/$e.landmarks.gt.json" "$out/$s-$e"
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
every = np.concatenate([np.array(d) for d in errs.values()])
means = [np.mean(d) for d in errs.values()]
print(f"\nall 21 scans x 48 points: {every.mean():.2f} mm mean, {np.percentile(every, 95):.2f} p95; "
      f"{sum(m < 1 for m in means)} of 48 points average under 1 mm, {sum(m < 2 for m in means)} under 2 mm")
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
    "$PY" "$here/tools/eval/rotate_scan.py" "$src/neutral.ply" "$src/gt/neutral.landmarks.gt.json" \
      "$out/turned/$s/$tag.ply" "$out/turned/$s/$tag.gt.json" $args
    detect_row "$s" "$tag" "$out/turned/$s/$tag.ply" "$out/$m.glb" "$out/turned/$s/$tag.gt.json" "$out/turned/$s/$tag"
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
