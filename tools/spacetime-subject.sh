#!/usr/bin/env bash
# Makes a subject folder of the real Spacetime Faces meshes (../shared/data/expressions/
# spacetime-faces: one person, neutral smile disgust surprise, one topology) for `facerig build`:
# each mesh re-oriented to facerig's frame (+y up, +z out of the face: (x,y,z) -> (-y,-x,-z)) and
# moved by the same vector so the neutral is centred; the landmarks are vertex ids placed once
# on the neutral (data/landmarks/spacetime-faces.json), so they follow every expression.
# The data is not copied into the project: the folder goes under build/ (or OUT_DIR).
# Usage: tools/spacetime-subject.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=../shared/data/expressions/spacetime-faces
OUT=${1:-build/spacetime-faces}
FACERIG=${FACERIG:-build/facerig}  # the CLI to use (tests pass their own)
[ -d "$SRC" ] || { echo "skipped: $SRC not found"; exit 0; }
mkdir -p "$OUT"
"$FACERIG" convert --quiet "$SRC/neutral.ply" --axes=-y,-x,-z -o "$OUT/neutral.ply" >/dev/null
# Centre of the neutral's bounding box, from facerig info.
centre=$("$FACERIG" info --json "$OUT/neutral.ply" |
  /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print(",".join(str(-(a+b)/2) for a,b in zip(j["bounds_min"], j["bounds_max"])))')
for e in neutral smile disgust surprise; do
  "$FACERIG" convert --quiet "$SRC/$e.ply" --axes=-y,-x,-z "--translate=$centre" -o "$OUT/$e.ply" >/dev/null
done
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
lm = json.load(open("data/landmarks/spacetime-faces.json"))["landmark_vertices"]
names = {"neutral": "neutral.ply", "joy": "smile.ply", "disgust": "disgust.ply", "surprise": "surprise.ply"}
subject = {"name": "spacetime-faces", "units": "mm",
           "expressions": {k: {"mesh": v, "landmark_vertices": lm} for k, v in names.items()}}
json.dump(subject, open(f"{out}/subject.json", "w"), indent=1)
print(f"wrote {out}/subject.json (neutral, joy = smile, disgust, surprise)")
PY
