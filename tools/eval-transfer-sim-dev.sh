#!/usr/bin/env bash
# Transfers a subject's rig onto another subject's neutral scan (its landmarks, correspondence
# from scratch) with each method, and scores the result against that person's true expressions
# (tools/eval/transfer_eval.py: eval_rig.py's error, plus the roughness of each shape against the
# truth's). "own" is the target's own rig from its captures (`facerig build`), "none" the neutral.
# Usage: tools/eval-transfer-sim-dev.sh [OUT_DIR] [BASE:TARGET ...]
#   BASE, TARGET: a ../shared/data/sim-dev subject name or a subject folder (e.g. one made by
#   `scansim.py subject --model sfm --seed 2 --expressions-from 1`: the same expressions at the
#   same intensities, where a perfect transfer has no error of its own).
#   default pairs: the same-intensity pairs of sim-dev (ict-s001 and ict-s003, both ways).
# FACERIG_TRANSFER_METHODS: methods to run (default "none bbox deformation").
# FACERIG_TRANSFER_ARGS: more options for `facerig transfer`; FACERIG_TRANSFER_TAG names the
#   results of such a variant (default: none). Results already in OUT_DIR are kept.
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=../shared
OUT=${1:-build/eval-transfer-sim-dev}
[ -d "$SHARED/data/sim-dev" ] || { echo "skipped: $SHARED/data/sim-dev not found"; exit 0; }
. tools/eval/python.sh  # PY: python3 with numpy, scipy, PIL
mkdir -p "$OUT"
shift || true
pairs=("$@")
((${#pairs[@]})) || pairs=(ict-s001:ict-s003 ict-s003:ict-s001)
methods=(${FACERIG_TRANSFER_METHODS:-none bbox deformation})
tag=${FACERIG_TRANSFER_TAG:+.$FACERIG_TRANSFER_TAG}
dir_of() { if [ -d "$1" ]; then echo "$1"; else echo "$SHARED/data/sim-dev/$1"; fi; }
export TRANSFER_EVAL_CACHE="$OUT/align-cache"
for pair in "${pairs[@]}"; do
  base=${pair%%:*} target=${pair##*:}
  bd=$(dir_of "$base") td=$(dir_of "$target") bn=$(basename "$base") tn=$(basename "$target")
  for s in "$bd" "$td"; do
    n=$(basename "$s")
    [ -f "$OUT/$n.glb" ] || build/facerig build --quiet "$s" -o "$OUT/$n.glb" >/dev/null
  done
  rigs=("$OUT/$tn.glb")
  for m in "${methods[@]}"; do
    r="$OUT/$bn-to-$tn.$m$tag"
    [ -f "$r.glb" ] || build/facerig transfer --quiet "$OUT/$bn.glb" --to "$td/neutral.ply" \
      --landmarks "$td/neutral.landmarks.json" --method "$m" ${FACERIG_TRANSFER_ARGS:-} -o "$r.glb" --report "$r.report.json" >/dev/null
    rigs+=("$r.glb")
  done
  [ -f "$OUT/$bn-to-$tn$tag.eval.json" ] || {
    $PY tools/eval/transfer_eval.py "$td" "${rigs[@]}" > "$OUT/$bn-to-$tn$tag.eval.json.tmp"
    mv "$OUT/$bn-to-$tn$tag.eval.json.tmp" "$OUT/$bn-to-$tn$tag.eval.json"
  }
done
$PY - "$OUT" "$tag" "${methods[*]}" "${pairs[@]}" <<'PY'
import json, os, sys
out, tag, methods, pairs = sys.argv[1], sys.argv[2], sys.argv[3].split(), sys.argv[4:]
cols = ["own"] + methods
tot = {}
for p in pairs:
    b, t = (os.path.basename(x) for x in p.split(":"))
    ev = json.load(open(f"{out}/{b}-to-{t}{tag}.eval.json"))
    by = {"own": ev[f"{out}/{t}.glb"]}
    for m in methods:
        by[m] = ev[f"{out}/{b}-to-{t}.{m}{tag}.glb"]
    print(f"{b} -> {t}{tag}: error mean / p95 mm, roughness mm (the truth's after |)")
    print(f"  {'shape':9s} {'size':>5s} " + " ".join(f"{c:>20s}" for c in cols) + "  truth")
    for e in by["own"]:
        row = " ".join(f"{by[c][e]['error']['mean']:6.2f} /{by[c][e]['error']['p95']:5.2f} ~{by[c][e]['roughness']:.3f}" for c in cols)
        print(f"  {e:9s} {by['own'][e]['true_size']['mean']:5.2f} {row}  ~{by['own'][e]['true_roughness']:.3f}")
        for c in cols:
            tot.setdefault(c, []).append((by[c][e]["error"]["mean"], by[c][e]["roughness"] / max(by[c][e]["true_roughness"], 1e-9)))
print("average over all pairs and shapes: " + ", ".join(
    f"{c} {sum(a for a, _ in v) / len(v):.3f} mm (roughness {sum(r for _, r in v) / len(v):.2f} x truth)" for c, v in tot.items()))
PY
