#!/usr/bin/env bash
# --use-texture against the geometry alone on the 21 sim-dev scans: per refined point (the
# outer lip and eyelid points), the mean error over each subject's seven scans without / with
# the texture, and the mean over all 48 points. Usage: tools/eval-detect-texture.sh [OUT]
# (default build/eval-detect/texture)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/build/eval-detect/texture}"
models="$here/build/eval-detect"
source "$here/tools/eval/detect_common.sh"
mkdir -p "$out"
for s in ict-s001 ict-s002 sfm-s001; do
  for e in neutral joy sadness fear anger surprise disgust; do
    "$fr" landmarks detect "$shared/data/sim-dev/$s/$e.ply" --model "$models/${s%%-*}.glb" --quiet -o "$out/$s-$e-geo.json" >/dev/null || [ $? = 3 ]
    "$fr" landmarks detect "$shared/data/sim-dev/$s/$e.ply" --model "$models/${s%%-*}.glb" --use-texture --quiet -o "$out/$s-$e-tex.json" >/dev/null || [ $? = 3 ]
  done
done
"$PY" - "$out" "$shared/data/sim-dev" <<'PY'
import json, sys
import numpy as np
out, sim = sys.argv[1:3]
pts = ['lip_upper_outer_r', 'lip_upper_outer_l', 'lip_lower_outer_l', 'lip_lower_outer_r',
       'eye_upper_r', 'eye_lower_r', 'eye_upper_l', 'eye_lower_l']
print('| subject | point | geometry mm | with texture mm |')
print('|---|---|---|---|')
for s in ['ict-s001', 'ict-s002', 'sfm-s001']:
    per = {t: {p: [] for p in pts} for t in ('geo', 'tex')}
    all48 = {'geo': [], 'tex': []}
    for e in ['neutral', 'joy', 'sadness', 'fear', 'anger', 'surprise', 'disgust']:
        gt = json.load(open(f'{sim}/{s}/gt/{e}.landmarks.gt.json'))['landmarks_material_snapped']
        for t in ('geo', 'tex'):
            det = json.load(open(f'{out}/{s}-{e}-{t}.json'))['landmarks']
            for p in pts:
                per[t][p].append(np.linalg.norm(np.subtract(det[p], gt[p])))
            all48[t].append(np.mean([np.linalg.norm(np.subtract(det[n], gt[n])) for n in gt]))
    for p in pts:
        print(f"| {s} | {p} | {np.mean(per['geo'][p]):.2f} | {np.mean(per['tex'][p]):.2f} |")
    print(f"| {s} | all 48 | {np.mean(all48['geo']):.3f} | {np.mean(all48['tex']):.3f} |")
PY
