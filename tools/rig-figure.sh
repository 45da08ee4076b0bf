#!/usr/bin/env bash
# Issue 18's look at a held-out-like rig: sim-dev ict-s002 (holes in every capture, the head
# moving between them) built with the default method, its neutral and three shapes at full weight
# from three-quarter (the view where the old renders showed a fin at the jaw and texture smeared
# over the eye sockets and beside the nostrils), one picture of four.
# Usage: tools/rig-figure.sh [OUT.png] [SUBJECT]   (default docs/rig-ict-s002-three-quarter.png, ict-s002)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-docs/rig-ict-s002-three-quarter.png}
S=${2:-ict-s002}
W=build/rig-figure
[ -d ../shared/data/sim-dev/$S ] || { echo "skipped: ../shared/data/sim-dev/$S not found"; exit 0; }
. tools/eval/python.sh  # PY: python3 with PIL
mkdir -p "$W"
build/facerig build --quiet "../shared/data/sim-dev/$S" -o "$W/$S.glb" >/dev/null
cells=()
for w in neutral joy=1 surprise=1 disgust=1; do
  name=${w%%=*}
  weights=(); [ "$w" != neutral ] && weights=(--weights "$w")
  build/facerig render --quiet "$W/$S.glb" "${weights[@]}" --view three-quarter --size 700x700 -o "$W/$name.png" >/dev/null
  cells+=("$W/$name.png")
done
"$PY" tools/eval/sheet.py "$OUT" 2 "${cells[@]}" --crop 0.12,0.05,0.92,0.95 --scale 0.75
