#!/usr/bin/env bash
# A rig built from detected landmarks against one built from the given landmarks, on the same
# sim-dev scans: each scored against the truth (../shared/tools/eval/eval_rig.py) and the two
# compared shape by shape (tools/eval/compare_rigs.py). Usage: tools/eval-detect-rig.sh [OUT]
# (default build/eval-detect/rigs; the models come from tools/eval-detect-sim-dev.sh's folder).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/build/eval-detect/rigs}"
models="$here/build/eval-detect"
source "$here/tools/eval/detect_common.sh"
mkdir -p "$out"
echo "| subject | shape | given: error vs truth mm (p95) | detected: error vs truth mm (p95) | detected - given mm (p95) | true shape mm |"
echo "|---|---|---|---|---|---|"
for s in ict-s001 ict-s002 sfm-s001; do
  m="${s%%-*}"
  src="$shared/data/sim-dev/$s"
  # The same scans with no landmark files: a subject.json naming the meshes only.
  mkdir -p "$out/$s-bare"
  "$PY" - "$src" "$out/$s-bare/subject.json" <<'PY'
import json, os, sys
src, dst = sys.argv[1:3]
s = json.load(open(os.path.join(src, 'subject.json')))
for e in s['expressions'].values():
    e['mesh'] = os.path.abspath(os.path.join(src, e['mesh']))
    e.pop('landmarks', None)
s['name'] += '-detected'
json.dump(s, open(dst, 'w'), indent=1)
PY
  "$fr" build "$src" -o "$out/$s-given.glb" --quiet >/dev/null
  "$fr" build "$out/$s-bare" --detect-landmarks --accept-unsure --model "$models/$m.glb" -o "$out/$s-detected.glb" --quiet >/dev/null
  # eval_rig.py reads GLB positions as metres (glTF's unit) and scores them in the subject's units.
  for k in given detected; do
    "$PY" "$shared/tools/eval/eval_rig.py" "$src" "$out/$s-$k.glb" > "$out/$s-$k.eval.json"
  done
  "$PY" "$here/tools/eval/compare_rigs.py" "$out/$s-given.glb" "$out/$s-detected.glb" --json > "$out/$s-compare.json"
  "$PY" - "$s" "$out/$s-given.eval.json" "$out/$s-detected.eval.json" "$out/$s-compare.json" <<'PY'
import json, sys
s, g, d, c = sys.argv[1:5]
g, d, c = json.load(open(g)), json.load(open(d)), json.load(open(c))
def shapes(e):
    return e.get('shapes', e)
for name, cmp in c['shapes'].items():
    eg, ed = shapes(g).get(name, {}), shapes(d).get(name, {})
    def fmt(e):
        err = e.get('error', e)
        return f"{err['mean']:.2f} ({err['p95']:.2f})" if 'mean' in err else '?'
    size = eg.get('true_size', {}).get('mean', float('nan'))
    print(f"| {s} | {name} | {fmt(eg)} | {fmt(ed)} | {cmp['mean']:.2f} ({cmp['p95']:.2f}) | {size:.2f} |")
PY
done
