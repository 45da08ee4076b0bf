"""Scores a rig built from meshes that already share one topology (registered captures, such as
Spacetime Faces or a modelling tool's export), against that topology's own correspondence.

usage: rig_vs_registered.py SUBJECT_DIR RIG.glb REPORT.json
Each rig vertex is located on the subject's neutral mesh (closest point: triangle and
barycentrics); the same barycentrics on expression k's mesh give where the data says that point
went. Brought home by the head motion the build removed (REPORT.json), that is the data's
displacement; the rig's shape k is compared with it (mean / p95 mm), which measures how far the
correspondence drifted on each expression. Only rig vertices within 1 mm of the neutral count.
"""
import json, os, sys
import numpy as np
here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "..", "shared", "tools", "eval"))
sys.path.insert(0, os.path.join(here, "..", "..", "..", "shared", "tools", "scansim"))
import meshio
from simcore import ClosestPoint

SCALE = {"mm": 1.0, "cm": 10.0, "dm": 100.0, "m": 1000.0}


def stats(d):
    return {"mean": round(float(np.mean(d)), 3), "p95": round(float(np.percentile(d, 95)), 3)}


def main():
    sd, rig, report = sys.argv[1:4]
    subject = json.load(open(os.path.join(sd, "subject.json")))
    rep = json.load(open(report))
    to_mm = SCALE[subject.get("units", "mm")]
    g = meshio.read_glb(rig)
    P0 = g["V"] * 1000.0 / to_mm                     # rig in the subject's units
    V0, F = meshio.read_mesh(os.path.join(sd, subject["expressions"]["neutral"]["mesh"]))[:2]
    Q, tri, bary, d = ClosestPoint(V0, F).query(P0)
    near = d <= 1.0 / to_mm
    out = {"rig_vertices": int(len(P0)), "on_neutral": int(near.sum()), "shapes": {}}
    for name, e in subject["expressions"].items():
        if name == "neutral" or name not in g["targets"]:
            continue
        Vk = meshio.read_mesh(os.path.join(sd, e["mesh"]))[0]
        m = rep["captures"][name]["motion_removed"]
        R, t = np.array(m["rotation"]), np.array(m["translation"])
        Y = (Vk[F[tri]] * bary[:, :, None]).sum(1)
        home = (Y - t) @ R                            # T^-1(y) = R^T (y - t)
        data_d = home - Q
        rig_d = g["targets"][name] * 1000.0 / to_mm
        err = np.linalg.norm(rig_d - data_d, axis=1)[near] * to_mm
        out["shapes"][name] = {"error_mm": stats(err), "data_size_mm": stats(np.linalg.norm(data_d, axis=1)[near] * to_mm)}
    print(json.dumps(out, indent=1))


main()
