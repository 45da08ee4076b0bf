#!/usr/bin/env bash
# The paper's Figure 5 for transfer, at a size where crinkles show: ict-s001's rig (built from
# ../shared/data/sim-dev) moved onto the flame scan and the Lee Perry-Smith head with the paper's
# bbox, the unanchored deformation transfer without smoothing (as before issue 19) and this
# version's default, each shape at full weight, front view; one sheet per target and method,
# then one picture: rows = target x method.
# Usage: tools/transfer-figure.sh [OUT.png] [SHAPES]   (default docs/transfer-figure.png, joy,surprise,disgust)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-docs/transfer-figure.png}
SHAPES=${2:-joy,surprise,disgust}
W=build/transfer-figure
[ -d ../shared/data/sim-dev ] || { echo "skipped: ../shared/data/sim-dev not found"; exit 0; }
mkdir -p "$W"
tools/real-scans.sh "$W/scans" >/dev/null
[ -f "$W/base.glb" ] || build/facerig build --quiet ../shared/data/sim-dev/ict-s001 -o "$W/base.glb" >/dev/null
rows=()
for t in flame lee-perry-smith; do
  scan="$W/scans/$t/neutral.obj"; [ -f "$scan" ] || scan="$W/scans/$t/neutral.ply"
  units=(); [ "$t" = flame ] && units=(--units m)
  for v in "bbox:--method bbox --smoothing 0" "before:--method deformation --smoothing 0 --anchor 0" "now:--method deformation"; do
    name=${v%%:*} args=${v#*:}
    build/facerig transfer --quiet "$W/base.glb" --to "$scan" --landmarks "$W/scans/$t/neutral.landmarks.json" "${units[@]}" \
      $args -o "$W/$t.$name.glb" >/dev/null
    build/facerig render --quiet "$W/$t.$name.glb" --sheet shapes --shapes "$SHAPES" --size 240x290 -o "$W/$t.$name.png" >/dev/null
    rows+=("$W/$t.$name.png:$t, $name")
  done
done
/usr/bin/python3 - "$OUT" "${rows[@]}" <<'PY'
import sys
from PIL import Image, ImageDraw
out, rows = sys.argv[1], sys.argv[2:]
ims = [(Image.open(r.split(":")[0]).convert("RGB"), r.split(":", 1)[1]) for r in rows]
w = max(i.width for i, _ in ims) + 150
h = sum(i.height for i, _ in ims)
sheet = Image.new("RGB", (w, h), "white")
y = 0
d = ImageDraw.Draw(sheet)
for im, label in ims:
    sheet.paste(im, (150, y))
    d.text((8, y + im.height // 2), label, fill="black")
    y += im.height
sheet.quantize(96).save(out, optimize=True)  # a palette keeps the docs small
print("wrote", out)
PY
