"""Where correspondence drift lies: per-vertex drift of a result folder (as scansim.py
eval-correspondence computes it), summarised by the nearest of the 48 landmark vertices.

usage: drift_regions.py SUBJECT_DIR RESULT_DIR EXPRESSION [--save DRIFT.npy]
"""
import json, os, sys
import numpy as np
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "shared", "tools", "scansim"))
import scansim, simcore, landmarks48 as L48  # noqa: E402


def main():
    sd, rd, e = sys.argv[1:4]
    subj = json.load(open(os.path.join(sd, "subject.json")))
    truth = json.load(open(os.path.join(sd, "gt", "truth.json")))
    res0 = scansim.read_mesh(scansim.find_result(rd, "neutral"))[0]
    rese = scansim.read_mesh(scansim.find_result(rd, e))[0]
    Vg0, Fg = scansim.read_mesh(scansim.gt_mesh_path(sd, "neutral", truth))
    Vge, _ = scansim.read_mesh(scansim.gt_mesh_path(sd, e, truth))
    _, t0, b0, d0 = simcore.ClosestPoint(Vg0, Fg).query(res0)
    target = (Vge[Fg[t0]] * b0[:, :, None]).sum(1)
    vec = rese - target
    drift = np.linalg.norm(vec, axis=1)
    ok = d0 <= 1.0
    near = np.argmin(((res0[:, None, :] - res0[None, :48, :]) ** 2).sum(-1), axis=1)
    print(f"{e}: drift mean {drift[ok].mean():.3f} p95 {np.percentile(drift[ok], 95):.3f} ({ok.sum()} vertices)")
    rows = []
    for k in range(48):
        m = ok & (near == k)
        if m.sum():
            rows.append((drift[m].mean(), L48.NAMES[k], m.sum(), np.percentile(drift[m], 95)))
    for mean, name, cnt, p95 in sorted(rows, reverse=True)[:15]:
        print(f"  {name:18s} {cnt:5d} vertices  mean {mean:6.2f}  p95 {p95:6.2f}")
    if "--save" in sys.argv:
        np.save(sys.argv[sys.argv.index("--save") + 1], np.c_[drift, vec, ok])


main()
