#!/usr/bin/env bash
# Issue 21's look at a face from one photo: sim-dev's photo-ict-s001 (a simulated photo of an
# ICT-FaceKit person, MIT) reconstructed with the ICT model (imported with its expressions, as
# tools/eval-reconstruct.sh does), from the front and the side, beside the person's true face
# (gt/face.gt.obj, turned back from the photo's pose) seen the same way.
# Usage: tools/reconstruct-figure.sh [OUT.png]   (default docs/reconstruct-photo-ict-s001.png)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-docs/reconstruct-photo-ict-s001.png}
D=../shared/data/sim-dev/photo-ict-s001
W=build/reconstruct-figure
[ -d "$D" ] || { echo "skipped: $D not found"; exit 0; }
. tools/eval/python.sh  # PY: python3 with numpy and PIL
mkdir -p "$W"
[ -f "$W/ict.glb" ] || build/facerig model import --ict ../shared/data/ict --expressions ../shared/data/ict/expressions \
  --max-modes 100 --quiet -o "$W/ict.glb" >/dev/null
build/facerig reconstruct "$D/photo.png" --landmarks "$D/photo.pts" --model "$W/ict.glb" --quiet -o "$W/face.glb" >/dev/null
# The true face in the model's frame: x_model = R^T (x_camera - t), in metres as the face GLB is.
"$PY" - "$D/gt/face.gt.obj" "$D/gt/truth.json" "$W/truth.obj" <<'PY'
import json, sys
import numpy as np
src, truth, out = sys.argv[1:4]
pose = json.load(open(truth))["pose"]
R, t = np.array(pose["R"]), np.array(pose["t"])
with open(src) as f, open(out, "w") as g:
    for line in f:
        if line.startswith("v "):
            x = R.T @ (np.array([float(v) for v in line.split()[1:4]]) - t)
            g.write("v %.6f %.6f %.6f\n" % tuple(x))
        elif line.startswith("f "):
            g.write(line)
PY
cells=("$D/photo.png")
for m in face.glb truth.obj; do
  for v in front left; do
    build/facerig render --quiet "$W/$m" --view $v --size 480x560 -o "$W/${m%.*}-$v.png" >/dev/null
    cells+=("$W/${m%.*}-$v.png")
  done
done
"$PY" tools/eval/sheet.py "$OUT" 5 "${cells[@]}" --height 560 --scale 0.6667
