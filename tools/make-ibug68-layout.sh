#!/usr/bin/env bash
# Regenerates data/template/ibug68.json: where the 68 iBUG points lie on the template.
# ICT-FaceKit ships the 68 landmark vertex ids of its neutral; `facerig model import --ict`
# corresponds the template onto that neutral and locates each of them on it (a triangle of the
# subdivided template and barycentric weights). Only those 68 surface points are kept: no
# ICT data. Usage: tools/make-ibug68-layout.sh [ICT_DIR]   (default ../shared/data/ict)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
ict="${1:-$here/../shared/data/ict}"
source "$here/tools/eval/python.sh"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$here/build/facerig" model import --ict "$ict" --quiet -o "$tmp/ict.glb" >/dev/null
"$PY" - "$tmp/ict.glb" "$here/data/template/ibug68.json" <<'PY'
import json, struct, sys
b = open(sys.argv[1], 'rb').read()
n = struct.unpack('<I', b[12:16])[0]
pts = json.loads(b[20:20 + n])['asset']['extras']['facerig']['model']['ibug68']
assert all(str(k) in pts for k in range(1, 69)), "ICT should give all 68 points"
out = {"name": "ibug68-on-template", "version": 1,
       "about": "points[\"k\"] is iBUG-68 point k (1-based): a triangle of the 9648-vertex template "
                "(faces numbered as the four subdivision steps llLL give them) and the weights of its "
                "corners. Located from ICT-FaceKit's 68 landmark vertices by tools/make-ibug68-layout.sh.",
       "contour": {"about": "iBUG points of the jaw outline that move along the jaw as the head turns (landmark "
                            "marching in the photo fit; the chin's points 7-11 stay fixed), right side then left, "
                            "as eos keeps its contour landmarks in its landmark mapping file",
                   "right": [1, 2, 3, 4, 5, 6], "left": [12, 13, 14, 15, 16, 17]},
       "points": pts}
with open(sys.argv[2], 'w') as f:
    f.write('{\n')
    f.write(',\n'.join(f'  {json.dumps(k)}: {json.dumps(v)}' for k, v in out.items() if k != 'points'))
    f.write(',\n  "points": {\n' + ',\n'.join(f'    "{k}": ' + json.dumps(pts[str(k)]) for k in range(1, 69)) + '\n  }\n}\n')
print('wrote', sys.argv[2])
PY
