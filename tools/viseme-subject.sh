#!/usr/bin/env bash
# Makes a subject folder of the MakeHuman head's visemes (../shared/data/visemes/makehuman: one
# topology, dm) for `facerig build`: neutral, the 14 Oculus visemes but sil (sil is the neutral)
# and eyes_closed = both blinks applied together (conventions.md), with the landmarks as vertex
# ids placed once on the neutral (data/landmarks/makehuman.json). The meshes are referenced,
# not copied; only eyes_closed.obj is written (the data is not copied into the project).
# Then: facerig build OUT -o VISEMES.glb; facerig speak FACE.glb "text" --visemes VISEMES.glb ...
# Usage: tools/viseme-subject.sh [OUT_DIR]   (default build/makehuman-visemes)
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=../shared/data/visemes/makehuman
OUT=${1:-build/makehuman-visemes}
[ -d "$SRC" ] || { echo "skipped: $SRC not found"; exit 0; }
mkdir -p "$OUT"
SRC_ABS=$(cd "$SRC" && pwd)
/usr/bin/python3 - "$SRC_ABS" "$OUT" <<'PY'
import json, sys
src, out = sys.argv[1], sys.argv[2]
def verts(path):
    return [l for l in open(path).read().splitlines()]
n = verts(f"{src}/neutral.obj"); l = verts(f"{src}/eyeBlinkLeft.obj"); r = verts(f"{src}/eyeBlinkRight.obj")
lines = []
for a, b, c in zip(n, l, r):
    if a.startswith("v "):
        pa, pb, pc = ([float(x) for x in s.split()[1:4]] for s in (a, b, c))
        lines.append("v " + " ".join(repr(pb[k] + pc[k] - pa[k]) for k in range(3)))
    elif a.startswith("mtllib") or a.startswith("usemtl"):
        continue
    else:
        lines.append(a)
open(f"{out}/eyes_closed.obj", "w").write("\n".join(lines) + "\n")
lm = json.load(open("data/landmarks/makehuman.json"))["landmark_vertices"]
names = ["PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "I", "O", "U"]
ex = {"neutral": {"mesh": f"{src}/neutral.obj", "landmark_vertices": lm}}
for v in names:
    ex[f"viseme_{v}"] = {"mesh": f"{src}/viseme_{v}.obj", "landmark_vertices": lm}
ex["eyes_closed"] = {"mesh": "eyes_closed.obj", "landmark_vertices": lm}
json.dump({"name": "makehuman-visemes", "units": "dm", "expressions": ex}, open(f"{out}/subject.json", "w"), indent=1)
print(f"wrote {out}/subject.json (neutral, 14 visemes, eyes_closed) and {out}/eyes_closed.obj")
PY
