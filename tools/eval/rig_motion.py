"""The head motion a `facerig build` report says it removed, against a simulated subject's truth.

usage: rig_motion.py SUBJECT_DIR REPORT.json RIG.glb
Prints JSON per expression: the angle between recovered and true rotation (degrees), and how far
apart the two motions put the rig's own vertices (mean / max mm), which folds rotation and
translation into one figure that does not depend on where the origin is.

Truth (gt/truth.json): x_scan = R_k x_model + t_k, so the motion from the neutral scan to scan k
is x_k = R_k R_0^T (x_0 - t_0) + t_k. The report gives T with x_k = R x_0 + t in the same frame.
"""
import json, os, sys
import numpy as np
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "tools", "eval"))
import meshio

SCALE = {"mm": 1.0, "cm": 10.0, "dm": 100.0, "m": 1000.0}


def angle_deg(R):
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))))


def main():
    sd, report, rig = sys.argv[1:4]
    truth = json.load(open(os.path.join(sd, "gt", "truth.json")))
    rep = json.load(open(report))
    units = rep.get("units", "mm")
    # GLB positions are metres; the report's translations are in the subject's units.
    V = meshio.read_glb(rig)["V"] * 1000.0 / SCALE[units]
    R0, t0 = np.array(truth["poses"]["neutral"]["R"]), np.array(truth["poses"]["neutral"]["t"])
    out = {}
    for name, c in rep["captures"].items():
        if name == "neutral" or name not in truth["poses"] or "motion_removed" not in c:
            continue
        m = c["motion_removed"]
        R, t = np.array(m["rotation"]), np.array(m["translation"])
        Rk, tk = np.array(truth["poses"][name]["R"]), np.array(truth["poses"][name]["t"])
        Rt = Rk @ R0.T
        tt = tk - Rt @ t0
        d = np.linalg.norm((V @ R.T + t) - (V @ Rt.T + tt), axis=1) * SCALE[units]
        out[name] = {"true_deg": round(angle_deg(Rt), 3), "recovered_deg": round(angle_deg(R), 3),
                     "rotation_error_deg": round(angle_deg(R.T @ Rt), 3),
                     "vertex_mean_mm": round(float(d.mean()), 3), "vertex_max_mm": round(float(d.max()), 3)}
    print(json.dumps(out, indent=1))


main()
