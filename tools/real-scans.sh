#!/usr/bin/env bash
# Prepares the real scans of ../shared/data/scans as neutral targets for `facerig transfer`
# (and correspond): a mesh in mm with facerig-48 landmarks, under OUT_DIR (default build/real-scans).
#  - flame-scan: its 51 iBUG points (18..68) with the jaw line filled from ICT's neutral
#    (facerig landmarks from-ibug68 --fill-from); metres, kept as they are (--units m).
#  - ict-identity000: an ICT identity (cm), landmarks at ICT's facerig-48 vertex ids.
#  - lee-perry-smith: no landmarks and arbitrary units: scaled to mm by the similarity fit of
#    ICT's neutral (1 unit = 50.2 mm), landmarks from tools/fit_landmarks.py (nearest vertices).
# Then, e.g.: facerig transfer RIG.glb --to OUT/flame/neutral.obj --landmarks OUT/flame/neutral.landmarks.json --units m -o FLAME.glb
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=../shared/data
OUT=${1:-build/real-scans}
FACERIG=${FACERIG:-build/facerig}
PY=/usr/bin/python3
[ -d "$SHARED/scans" ] && [ -d "$SHARED/ict" ] || { echo "skipped: $SHARED/scans or $SHARED/ict not found"; exit 0; }
mkdir -p "$OUT/flame" "$OUT/lee-perry-smith"
# ICT's 68 iBUG points on its neutral, as 'N x y z' lines (cm; only their layout matters).
$PY - "$SHARED/ict" "$OUT/ict68.txt" <<'PY'
import sys
d, out = sys.argv[1], sys.argv[2]
V = [list(map(float, l.split()[1:4])) for l in open(f"{d}/generic_neutral_mesh.obj") if l.startswith("v ")]
ids = [int(l) for l in open(f"{d}/ict_multipie68_landmark_vertex_indices.txt") if l.strip() and not l.startswith("#")]
open(out, "w").write("".join(f"{k + 1} {V[i][0]} {V[i][1]} {V[i][2]}\n" for k, i in enumerate(ids)))
PY
cp "$SHARED/scans/flame-scan/scan.obj" "$OUT/flame/neutral.obj"
"$FACERIG" landmarks from-ibug68 --quiet "$OUT/flame/neutral.obj" "$SHARED/scans/flame-scan/scan_lmks_51.txt" \
  --fill-from "$OUT/ict68.txt" -o "$OUT/flame/neutral.landmarks.json" >/dev/null
"$FACERIG" convert --quiet "$SHARED/scans/lee-perry-smith/LeePerrySmith.obj" --scale 50.2 --units mm \
  -o "$OUT/lee-perry-smith/neutral.ply" >/dev/null
$PY tools/fit_landmarks.py "$SHARED/ict/generic_neutral_mesh.obj" "$SHARED/ict/facerig48.json" \
  "$OUT/lee-perry-smith/neutral.ply" "$OUT/lee-perry-smith/landmark_vertices.json" \
  --landmarks "$OUT/lee-perry-smith/neutral.landmarks.json" >/dev/null
# ICT identity 0 (neutral + its first identity mode, cm): landmarks at ICT's facerig-48 vertex ids.
mkdir -p "$OUT/ict-identity000"
$PY - "$SHARED/ict" "$OUT/ict-identity000" <<'PY'
import json, sys
d, out = sys.argv[1], sys.argv[2]
lines = open(f"{d}/identities/identity000.obj").read().splitlines()
V = [list(map(float, l.split()[1:4])) for l in lines if l.startswith("v ")]
ids = json.load(open(f"{d}/facerig48.json"))["landmark_vertices"]
json.dump({"convention": "facerig-48", "landmarks": {n: V[i] for n, i in ids.items()}},
          open(f"{out}/neutral.landmarks.json", "w"), indent=1)
PY
cp "$SHARED/ict/identities/identity000.obj" "$OUT/ict-identity000/neutral.obj"
echo "wrote $OUT/flame/neutral.{obj,landmarks.json} (m), $OUT/lee-perry-smith/neutral.{ply,landmarks.json} (mm)" \
     "and $OUT/ict-identity000/neutral.{obj,landmarks.json} (cm)"
