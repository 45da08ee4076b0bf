"""Detection runs side by side: for each sim-dev scan detected with the model that made the person
(OUT/<subject>-<expression>-<model>.err.json, as tools/eval-detect-verdict.sh writes them), the
mean / worst error over the points the scanner saw, one column per run; then each run's mean over
those scans, the mean over every detection in the folder (all 48 points, the other model and the
real person included), and the mean error of every constructed point (landmarks-48.md's rule points).

usage: detect_compare.py RUN_DIR [RUN_DIR ...]
"""
import glob, json, os, sys
import numpy as np
HERE = os.path.dirname(os.path.abspath(__file__))
SIMDEV = os.path.join(HERE, "..", "..", "..", "shared", "data", "sim-dev")
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "shared", "tools", "scansim"))
import landmarks48 as L  # noqa: E402


def main():
    runs = sys.argv[1:]
    constructed = [name for _, name, kind, _ in L.FACERIG48 if kind == "con"]
    per_point = {d: {n: [] for n in L.NAMES} for d in runs}
    means = {d: [] for d in runs}
    for f in sorted(glob.glob(os.path.join(runs[0], "*.err.json"))):
        base = os.path.basename(f)[: -len(".err.json")]
        parts = base.split("-")
        subject, expression, model = "-".join(parts[:2]), parts[2], parts[3]
        if not subject.startswith(model + "-"):
            continue  # the other model, or the real person: no model made it
        gt = json.load(open(os.path.join(SIMDEV, subject, "gt", expression + ".landmarks.gt.json")))
        seen = [n for n in L.NAMES if np.linalg.norm(np.subtract(gt["landmarks_material_snapped"][n],
                                                                 gt["landmarks_material"][n])) < 0.5]
        row = f"{base:26s}"
        for d in runs:
            pp = json.load(open(os.path.join(d, base + ".err.json")))["per_point"]
            errors = [pp[n] for n in seen]
            for n in seen:
                per_point[d][n].append(pp[n])
            means[d].append(np.mean(errors))
            row += f"  {np.mean(errors):5.2f} / {max(errors):4.1f}"
        print(row)
    print(f"{'mean over ' + str(len(means[runs[0]])) + ' scans':26s}" + "".join(f"  {np.mean(means[d]):5.3f}       " for d in runs))
    # Every detection of the runs (both models, the real person too), each by its file's mean
    # over all 48 points.
    every = sorted(os.path.basename(f) for f in glob.glob(os.path.join(runs[0], "*.err.json")))
    print(f"{'every point, ' + str(len(every)) + ' runs':26s}" +
          "".join(f"  {np.mean([json.load(open(os.path.join(d, f)))['mean'] for f in every]):5.3f}       " for d in runs))
    for n in constructed:
        print(f"{n:26s}" + "".join(f"  {np.mean(per_point[d][n]):5.2f}        " for d in runs))


main()
