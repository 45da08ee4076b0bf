#!/usr/bin/env bash
# docs/arkit.md's sheet: ARKit's 52 shapes made by `facerig arkit` on the Lee Perry-Smith head
# (CC BY 3.0, see the attribution in docs/arkit.md), each at full weight, front view, from
# ICT-FaceKit's expressions (`facerig model import --ict --expressions`).
# And the same on a face from a photo: sim-dev's photo-ict-s001 (a simulated photo of an ICT-FaceKit
# person, MIT) reconstructed with ICT's model (`facerig reconstruct --neutral`).
# Usage: tools/arkit-figure.sh [OUT.png] [PHOTO_OUT.png]
#   (default docs/arkit-lee-perry-smith.png, docs/arkit-photo-ict-s001.png)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-docs/arkit-lee-perry-smith.png}
PHOTO_OUT=${2:-docs/arkit-photo-ict-s001.png}
W=build/arkit-figure
[ -d ../shared/data/ict/expressions ] && [ -d ../shared/data/scans ] || { echo "skipped: ../shared/data/ict or scans not found"; exit 0; }
mkdir -p "$W"
tools/real-scans.sh "$W/scans" >/dev/null
[ -f "$W/ict.glb" ] || build/facerig model import --ict ../shared/data/ict --expressions ../shared/data/ict/expressions \
  --max-modes 100 --quiet -o "$W/ict.glb" >/dev/null
build/facerig arkit "$W/scans/lee-perry-smith/neutral.ply" --landmarks "$W/scans/lee-perry-smith/neutral.landmarks.json" \
  --source "$W/ict.glb" -o "$W/lps.glb" --report "$W/lps.json" --quiet >/dev/null 2>&1
shapes=$(/usr/bin/python3 -c "import json; print(','.join(list(json.load(open('$W/lps.json'))['arkit']['from'])))")
build/facerig render --quiet "$W/lps.glb" --sheet shapes --shapes "$shapes" --size 160x190 -o "$W/sheet.png" >/dev/null
/usr/bin/python3 -c "
from PIL import Image
Image.open('$W/sheet.png').convert('RGB').quantize(128).save('$OUT', optimize=True)"
echo "wrote $OUT"
photo=../shared/data/sim-dev/photo-ict-s001
build/facerig reconstruct "$photo/photo.png" --landmarks "$photo/photo.pts" --model "$W/ict.glb" --neutral -o "$W/photo-face.glb" --quiet >/dev/null
build/facerig arkit "$W/photo-face.glb" --source "$W/ict.glb" -o "$W/photo-arkit.glb" --quiet >/dev/null 2>&1
build/facerig render --quiet "$W/photo-arkit.glb" --sheet shapes --shapes "$shapes" --size 160x190 -o "$W/photo-sheet.png" >/dev/null
/usr/bin/python3 -c "
from PIL import Image
Image.open('$W/photo-sheet.png').convert('RGB').quantize(128).save('$PHOTO_OUT', optimize=True)"
echo "wrote $PHOTO_OUT"
