#!/usr/bin/env bash
# Makes a subject folder of the MakeHuman head's visemes (../shared/data/visemes/makehuman: one
# topology, dm) for `facerig build`: neutral, the 14 Oculus visemes but sil (sil is the neutral)
# and eyes_closed = both blinks applied together (conventions.md), with the landmarks as vertex
# ids placed once on the neutral (data/landmarks/makehuman.json). The meshes are referenced,
# not copied; only eyes_closed.obj is written (the data is not copied into the project).
# Then: facerig build OUT -o VISEMES.glb; facerig speak FACE.glb "text" --visemes VISEMES.glb ...
# With `readyplayerme` as the second argument, the same from the Ready Player Me avatar's head
# (../shared/data/visemes/readyplayerme/brunette-t.glb, mesh Wolf3D_Head, m): every shape is one
# of its morph targets, and the two blinks become eyes_closed when the rig is built.
# Usage: tools/viseme-subject.sh [OUT_DIR] [makehuman|readyplayerme]   (default build/makehuman-visemes)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-build/makehuman-visemes}
SOURCE=${2:-makehuman}
if [ "$SOURCE" = readyplayerme ]; then
  SRC=../shared/data/visemes/readyplayerme
  [ -d "$SRC" ] || { echo "skipped: $SRC not found"; exit 0; }
  mkdir -p "$OUT"
  /usr/bin/python3 - "$(cd "$SRC" && pwd)/brunette-t.glb" "$OUT" <<'PY'
import json, sys
glb, out = sys.argv[1], sys.argv[2]
lm = json.load(open("data/landmarks/readyplayerme.json"))["landmark_vertices"]
names = ["PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "I", "O", "U"]
entry = lambda target=None: dict({"mesh": glb, "gltf_mesh": "Wolf3D_Head", "landmark_vertices": lm},
                                 **({"morph_target": target} if target else {}))
ex = {"neutral": entry()}
for v in names:
    ex[f"viseme_{v}"] = entry(f"viseme_{v}")
ex["eyeBlinkLeft"] = entry("eyeBlinkLeft")
ex["eyeBlinkRight"] = entry("eyeBlinkRight")
json.dump({"name": "readyplayerme-visemes", "units": "m", "expressions": ex}, open(f"{out}/subject.json", "w"), indent=1)
print(f"wrote {out}/subject.json (neutral, 14 visemes, both blinks)")
PY
  exit 0
fi
SRC=../shared/data/visemes/makehuman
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
