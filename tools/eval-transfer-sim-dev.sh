#!/usr/bin/env bash
# Transfers each sim-dev subject's rig onto every other subject's neutral scan (its landmarks,
# correspondence from scratch) with each method, and scores the result against that person's
# true expressions (../shared/tools/eval/eval_rig.py; "none" = the neutral, doing nothing).
# Usage: tools/eval-transfer-sim-dev.sh [OUT_DIR] [BASE:TARGET ...]
#   default pairs: every subject onto every other (6 pairs, 18 scorings of ~1.5 min each);
#   results already in OUT_DIR are kept.
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=../shared
OUT=${1:-build/eval-transfer-sim-dev}
[ -d "$SHARED/data/sim-dev" ] || { echo "skipped: $SHARED/data/sim-dev not found"; exit 0; }
. tools/eval/python.sh  # PY: python3 with numpy, scipy, PIL
mkdir -p "$OUT"
subjects=(ict-s001 ict-s002 sfm-s001)
shift || true
pairs=("$@")
if ((${#pairs[@]} == 0)); then
  for b in "${subjects[@]}"; do for t in "${subjects[@]}"; do [ "$b" != "$t" ] && pairs+=("$b:$t"); done; done
fi
for s in "${subjects[@]}"; do
  [ -f "$OUT/$s.glb" ] || build/facerig build --quiet "$SHARED/data/sim-dev/$s" -o "$OUT/$s.glb" >/dev/null
done
for pair in "${pairs[@]}"; do
  base=${pair%%:*} target=${pair##*:}
  {
    d="$SHARED/data/sim-dev/$target"
    for m in none bbox deformation; do
      r="$OUT/$base-to-$target.$m"
      [ -f "$r.eval.json" ] && continue
      build/facerig transfer --quiet "$OUT/$base.glb" --to "$d/neutral.ply" --landmarks "$d/neutral.landmarks.json" \
        --method $m -o "$r.glb" --report "$r.report.json" >/dev/null
      $PY "$SHARED/tools/eval/eval_rig.py" "$d" "$r.glb" > "$r.eval.json.tmp" && mv "$r.eval.json.tmp" "$r.eval.json"
    done
  }
done
$PY - "$OUT" "${pairs[@]}" <<'PY'
import json, sys
out, pairs = sys.argv[1], sys.argv[2:]
tot = {}
for p in pairs:
        b, t = p.split(":")
        print(f"{b} -> {t}   error mean / p95 mm per method (true size mean)")
        ev = {m: json.load(open(f"{out}/{b}-to-{t}.{m}.eval.json"))["shapes"] for m in ("none", "bbox", "deformation")}
        for e in ev["none"]:
            row = "  ".join(f"{m} {ev[m][e]['error']['mean']:5.2f} / {ev[m][e]['error']['p95']:5.2f}" for m in ev)
            print(f"  {e:9s} {row}   ({ev['none'][e]['true_size']['mean']:.2f})")
            for m in ev: tot.setdefault(m, []).append(ev[m][e]["error"]["mean"])
print("average over all pairs and expressions: " + ", ".join(f"{m} {sum(v)/len(v):.3f} mm" for m, v in tot.items()))
PY
