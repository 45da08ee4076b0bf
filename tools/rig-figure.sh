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
"$PY" - "$OUT" "${cells[@]}" <<'PY'
import sys
from PIL import Image
out, cells = sys.argv[1], [Image.open(c).convert("RGB") for c in sys.argv[2:]]
w, h = cells[0].size
crop = (int(0.12 * w), int(0.05 * h), int(0.92 * w), int(0.95 * h))
cells = [c.crop(crop) for c in cells]
cw, ch = cells[0].size
sheet = Image.new("RGB", (2 * cw, 2 * ch), "white")
for i, c in enumerate(cells):
    sheet.paste(c, ((i % 2) * cw, (i // 2) * ch))
sheet = sheet.resize((sheet.size[0] * 3 // 4, sheet.size[1] * 3 // 4), Image.LANCZOS)
sheet.save(out, optimize=True)
print(f"wrote {out} ({sheet.size[0]}x{sheet.size[1]})")
PY
