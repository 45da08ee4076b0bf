"""Transfer runs side by side, from the scores tools/eval-transfer-sim-dev.sh left in OUT
(OUT/<base>-to-<target>[.<tag>].eval.json): one row per pair and shape, the mean error of each
column; then each column's mean, and for each column how many shapes lie above the `--against`
column and how far (the issue's "deformation at or below bbox on every expression"), and how
many lie more than 0.3 mm above the target's own rig.

usage: transfer_compare.py OUT [--against LABEL] LABEL=SPEC [LABEL=SPEC ...]
  SPEC: own (the target's own rig), or METHOD[.TAG] as the script names its results
        (e.g. deformation, bbox.paper, deformation.uniform)
example: transfer_compare.py OUT --against paper own paper=bbox.paper now=deformation
"""
import glob, json, os, sys


def rig_scores(out, pair, spec):
    target = pair.split("-to-")[1]
    if spec == "own":
        files, key = sorted(glob.glob(os.path.join(out, pair + "*.eval.json"))), os.path.join(out, target + ".glb")
    else:
        tag = spec.split(".", 1)[1] if "." in spec else ""
        files = [os.path.join(out, f"{pair}.{tag}.eval.json" if tag else f"{pair}.eval.json")]
        key = os.path.join(out, f"{pair}.{spec}.glb")
    for f in files:
        if os.path.exists(f):
            j = json.load(open(f))
            for k, v in j.items():
                if os.path.abspath(k) == os.path.abspath(key):
                    return v
    sys.exit(f"transfer_compare: no scores for {spec} of {pair} in {out}")


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    out, args = args[0], args[1:]
    against = None
    if args[:1] == ["--against"]:
        against, args = args[1], args[2:]
    cols = [a.split("=", 1) if "=" in a else (a, a) for a in args]
    pairs = sorted({os.path.basename(f).split(".")[0] for f in glob.glob(os.path.join(out, "*-to-*.eval.json"))})
    errs = {label: [] for label, _ in cols}
    print("| pair | shape | " + " | ".join(label for label, _ in cols) + " |")
    print("|---|---|" + "---|" * len(cols))
    for pair in pairs:
        scores = {label: rig_scores(out, pair, spec) for label, spec in cols}
        for shape in scores[cols[0][0]]:
            row = [scores[label][shape]["error"]["mean"] for label, _ in cols]
            for (label, _), e in zip(cols, row):
                errs[label].append(e)
            print(f"| {pair.replace('-to-', ' → ')} | {shape} | " + " | ".join(f"{e:.3f}" for e in row) + " |")
    n = len(errs[cols[0][0]])
    print(f"| all {n} | mean | " + " | ".join(f"{sum(errs[l]) / n:.3f}" for l, _ in cols) + " |")
    own = next((l for l, s in cols if s == "own"), None)
    for label, spec in cols:
        if spec == "own":
            continue
        parts = []
        if against and label != against:
            above = [e - a for e, a in zip(errs[label], errs[against]) if e > a]
            parts.append(f"above {against} on {len(above)} of {n}" + (f" (by up to {max(above):.3f} mm)" if above else ""))
        if own:
            gap = [e - o for e, o in zip(errs[label], errs[own])]
            parts.append(f"more than 0.3 mm above the own rig on {sum(g > 0.3 for g in gap)}, worst {max(gap):+.3f} mm")
        print(f"{label}: " + "; ".join(parts))


main()
