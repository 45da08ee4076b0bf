# Sourced by the detection evaluations: PY, fr, shared, and the two shared face models in
# template topology, imported once into $models (ICT-FaceKit with its 57 expressions as ict.glb,
# the Surrey Face Model with its six as sfm.glb). Needs $here and $models set.
shared="$here/../shared"
fr="$here/build/facerig"
source "$here/tools/eval/python.sh"
mkdir -p "$models"
[ -f "$models/ict.glb" ] || "$fr" model import --ict "$shared/data/ict" --expressions "$shared/data/ict/expressions" \
  --max-modes 100 --quiet -o "$models/ict.glb" >/dev/null
[ -f "$models/sfm.glb" ] || "$fr" model import --sfm "$shared/data/sfm/sfm_shape_3448.bin" \
  --expressions "$shared/data/sfm/expression_blendshapes_3448.bin" --max-modes 100 --quiet -o "$models/sfm.glb" >/dev/null

# detect_row LABEL1 LABEL2 SCAN MODEL GT OUTBASE [detect options...]: detects SCAN's landmarks into
# OUTBASE.json (report OUTBASE.report.json) and prints a table row: mean, p95, worst point, ms
# against GT (a sim-dev gt landmark file, or one made by tools/eval/rotate_scan.py).
detect_row() {
  local a="$1" b="$2" scan="$3" model="$4" gt="$5" base="$6"
  shift 6
  "$fr" landmarks detect "$scan" --model "$model" --quiet -o "$base.json" --report "$base.report.json" "$@" >/dev/null || [ $? = 3 ]  # 3: not sure, written all the same
  "$PY" - "$a" "$b" "$base.json" "$gt" "$base.report.json" "$here/tools/eval/landmark_error.py" <<'PY'
import json, subprocess, sys
a, b, det, gt, rep, scorer = sys.argv[1:7]
r = json.loads(subprocess.check_output([sys.executable, scorer, det, gt, '--json']))
ms = json.load(open(rep))['ms']
print(f"| {a} | {b} | {r['mean']:.2f} | {r['p95']:.2f} | {r['worst']} ({r['max']:.1f}) | {ms:.0f} |")
PY
}
