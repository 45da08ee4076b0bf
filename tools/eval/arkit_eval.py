"""Scores an ARKit rig (facerig arkit) of a simulated ICT person against the person's true ARKit
shapes: ICT-FaceKit's expression deltas (each expression OBJ minus the generic neutral, the same
offsets on every identity, as scansim builds its people), in the neutral scan's frame.

usage: arkit_eval.py SUBJECT_DIR RIG.glb [ICT_DIR]
Prints JSON per ARKit shape: mean error and the true shape's mean size (mm) over the rig's
vertices that lie on the true face (within 2 mm), and error / size; and the worst ratio.
"""
import json, os, sys
import numpy as np
HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.join(HERE, "..", "..", "..", "shared")
sys.path.insert(0, os.path.join(SHARED, "tools", "eval"))
sys.path.insert(0, os.path.join(SHARED, "tools", "scansim"))
import meshio  # noqa: E402
from simcore import ClosestPoint  # noqa: E402
from scansim import read_obj  # noqa: E402


def ict_name(arkit):
    """The ICT-FaceKit expressions an ARKit shape is made of."""
    if arkit in ("browInnerUp", "cheekPuff"):
        return [arkit + "_L", arkit + "_R"]
    if arkit in ("mouthLeft", "mouthRight", "jawLeft", "jawRight"):
        return [arkit]
    for side, suffix in (("Left", "_L"), ("Right", "_R")):
        if arkit.endswith(side):
            return [arkit[: -len(side)] + suffix]
    return [arkit]


def main():
    sd, rig = sys.argv[1], sys.argv[2]
    ict = sys.argv[3] if len(sys.argv) > 3 else os.path.join(SHARED, "data", "ict")
    truth = json.load(open(os.path.join(sd, "gt", "truth.json")))
    R0 = np.array(truth["poses"]["neutral"]["R"])
    g = meshio.read_glb(rig)
    V = g["V"] * 1000.0
    Vg, Fg = read_obj(os.path.join(sd, "gt", "neutral.gt.obj"))
    Q, tri, bary, d = ClosestPoint(Vg, Fg).query(V)
    inside = d <= 2.0
    N0, _ = read_obj(os.path.join(ict, "generic_neutral_mesh.obj"))
    out, ratios = {}, []
    for name, D in g["targets"].items():
        parts = ict_name(name)
        files = [os.path.join(ict, "expressions", p + ".obj") for p in parts]
        if not all(os.path.exists(f) for f in files):
            out[name] = "no ICT expression"
            continue
        delta = sum(read_obj(f)[0] - N0 for f in files) * 10.0 @ R0.T  # cm -> mm, model -> scan frame
        true = (delta[Fg[tri]] * bary[:, :, None]).sum(1)
        err = np.linalg.norm(D * 1000.0 - true, axis=1)[inside]
        size = np.linalg.norm(true, axis=1)[inside]
        r = float(err.mean() / max(size.mean(), 1e-9))
        ratios.append((r, name))
        out[name] = {"error_mean": round(float(err.mean()), 3), "size_mean": round(float(size.mean()), 3),
                     "ratio": round(r, 3)}
    worst = max(ratios)
    out["_summary"] = {"shapes": len(ratios), "worst_ratio": round(worst[0], 3), "worst": worst[1],
                       "within_0.35": sum(1 for r, _ in ratios if r <= 0.35),
                       "mean_ratio": round(float(np.mean([r for r, _ in ratios])), 3)}
    print(json.dumps(out, indent=1))


main()
