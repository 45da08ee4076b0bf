#!/usr/bin/env bash
# Corresponds every sim-dev subject and scores it with the project's own scorer
# (../shared/tools/scansim/scansim.py eval-correspondence), printing drift per expression.
# Usage: tools/eval-sim-dev.sh [OUT_DIR] [subject ...]   (default: all ict-/sfm- subjects)
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=../shared
OUT=${1:-build/eval-sim-dev}
shift || true
[ -d "$SHARED/data/sim-dev" ] || { echo "skipped: $SHARED/data/sim-dev not found"; exit 0; }
. tools/eval/python.sh  # PY: python3 with numpy, scipy, PIL
subjects=("$@")
if ((${#subjects[@]} == 0)); then
  for d in "$SHARED"/data/sim-dev/*/; do
    [ -f "$d/subject.json" ] && subjects+=("$(basename "$d")")
  done
fi
mkdir -p "$OUT"
for s in "${subjects[@]}"; do
  # FACERIG_CORRESPOND_ARGS adds options (e.g. --trust-landmarks for the paper's pinning).
  build/facerig correspond --quiet ${FACERIG_CORRESPOND_ARGS:-} --subject "$SHARED/data/sim-dev/$s" -o "$OUT/$s" >/dev/null
  $PY "$SHARED/tools/scansim/scansim.py" eval-correspondence --subject "$SHARED/data/sim-dev/$s" \
      --result-dir "$OUT/$s" --landmark-vertices first48 --out "$OUT/$s.eval.json" >/dev/null
  $PY - "$OUT/$s.eval.json" "$s" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]}")
print(f"  {'expression':10s} {'drift mean':>10s} {'p95':>7s} {'inside mean':>11s} {'p95':>7s} {'resid mean':>10s} {'p95':>7s}")
per = r["expressions"]
for name, e in per.items():
    if not isinstance(e, dict) or "drift" not in e: continue
    d, di, rs = e["drift"], e.get("drift_inside", e["drift"]), e["residual_to_scan"]
    print(f"  {name:10s} {d['mean']:10.3f} {d['p95']:7.3f} {di['mean']:11.3f} {di['p95']:7.3f} {rs['mean']:10.3f} {rs['p95']:7.3f}")
PY
done
# Averages over every expression scan (neutral excluded), as the issue reports them.
/usr/bin/python3 - "$OUT" "${subjects[@]}" <<'PY'
import json, sys
out, subs = sys.argv[1], sys.argv[2:]
m, p, scans = [], [], []
for s in subs:
    r = json.load(open(f"{out}/{s}.eval.json"))
    for name, e in r["expressions"].items():
        if name == "neutral" or "drift" not in e: continue
        m.append(e["drift"]["mean"]); p.append(e["drift"]["p95"]); scans.append(f"{s} {name}")
if m:
    print(f"average over {len(m)} expression scans: drift mean {sum(m)/len(m):.3f} mm, p95 {sum(p)/len(p):.3f} mm")
    wm, wp = max(range(len(m)), key=m.__getitem__), max(range(len(p)), key=p.__getitem__)
    print(f"worst mean {m[wm]:.2f} mm ({scans[wm]}), worst p95 {p[wp]:.2f} mm ({scans[wp]}); "
          f"{sum(1 for a, b in zip(m, p) if a <= 1.0 and b <= 3.0)} of {len(m)} within 1.0 / 3.0 mm (issue 18's goal)")
PY
