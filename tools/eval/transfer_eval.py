"""Scores several rigs that share one neutral (transfers onto one target) against a simulated
subject's truth, as ../shared/tools/eval/eval_rig.py does, plus a roughness figure.

usage: transfer_eval.py SUBJECT_DIR RIG.glb [RIG.glb ...]
Prints JSON {rig: {shape: {error, true_size, roughness, true_roughness}}}.

error / true_size: eval_rig.py's figures (the rig neutral aligned rigidly to the true neutral
surface by the same ICP, the true displacement of the same point of the face, vertices within
2 mm of the truth). The alignment is computed once per distinct neutral and reused: rigs that
share a neutral (every transfer onto one target) cost one alignment, not one each.

roughness: mean over the same vertices of |d_i - mean of d over i's one-ring| (mm), the uniform
Laplacian of the displacement field d on the rig's triangles: a smooth field scores near 0,
crinkles (neighbours moving differently) raise it. true_roughness is the same figure of the true
displacement sampled at the rig's vertices.
"""
import hashlib, json, os, sys
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.join(HERE, "..", "..", "..", "shared", "tools")
sys.path.insert(0, os.path.join(SHARED, "eval"))
sys.path.insert(0, os.path.join(SHARED, "scansim"))
import meshio
from simcore import ClosestPoint
from scansim import read_obj


def kabsch(P, Q):
    pc, qc = P.mean(0), Q.mean(0)
    U, _, Vt = np.linalg.svd((P - pc).T @ (Q - qc))
    D = np.diag([1, 1, np.sign(np.linalg.det(U @ Vt))])
    R = (U @ D @ Vt).T
    return R, qc - R @ pc


def align(V, Vg0, cp):
    # eval_rig.py's ICP: from the centroid, a 4000-vertex sample, trimmed to 90 % after 20 rounds
    R, t = np.eye(3), Vg0.mean(0) - V.mean(0)
    sub = V[np.random.default_rng(0).choice(len(V), min(len(V), 4000), replace=False)]
    for it in range(200):
        X = sub @ R.T + t
        Q, _, _, d = cp.query(X)
        keep = d <= np.percentile(d, 90 if it > 20 else 100)
        R2, t2 = kabsch(X[keep], Q[keep])
        R, t = R2 @ R, R2 @ t + t2
        if np.abs(R2 - np.eye(3)).max() < 1e-9 and np.linalg.norm(t2) < 1e-7:
            break
    return R, t


def laplacian_norm(F, n, D):
    """|D_i - mean over the one-ring of D| per vertex (uniform Laplacian), n vertices."""
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    e = np.unique(np.sort(e, 1), axis=0)
    S = np.zeros((n, 3)); c = np.zeros(n)
    np.add.at(S, e[:, 0], D[e[:, 1]]); np.add.at(S, e[:, 1], D[e[:, 0]])
    np.add.at(c, e[:, 0], 1); np.add.at(c, e[:, 1], 1)
    return np.linalg.norm(D - S / np.maximum(c, 1)[:, None], axis=1)


def stats(d):
    return {"mean": round(float(np.mean(d)), 3), "p95": round(float(np.percentile(d, 95)), 3)}


def main():
    sd, rigs = sys.argv[1], sys.argv[2:]
    truth = json.load(open(os.path.join(sd, "gt", "truth.json")))
    units = json.load(open(os.path.join(sd, "subject.json"))).get("units", "mm")
    m_to_subject = {"m": 1.0, "dm": 10.0, "cm": 100.0, "mm": 1000.0}[units]
    Vg0, Fg = read_obj(os.path.join(sd, "gt", "neutral.gt.obj"))
    cp = ClosestPoint(Vg0, Fg)
    cache_dir = os.environ.get("TRANSFER_EVAL_CACHE")  # alignments kept across runs (keyed by the neutral)
    if cache_dir:
        os.makedirs(cache_dir, exist_ok=True)
    R0, t0 = np.array(truth["poses"]["neutral"]["R"]), np.array(truth["poses"]["neutral"]["t"])
    gt = {}
    cache = {}
    out = {}
    for rig in rigs:
        g = meshio.read_glb(rig)
        V = g["V"] * m_to_subject
        key = hashlib.sha1(V.tobytes()).hexdigest()
        disk = os.path.join(cache_dir, f"{key}.npz") if cache_dir else None
        if key not in cache and disk and os.path.exists(disk):
            z = np.load(disk)
            cache[key] = tuple(z[k] for k in ("R", "t", "Q", "tri", "bary", "inside"))
        if key not in cache:
            R, t = align(V, Vg0, cp)
            Q, tri, bary, d = cp.query(V @ R.T + t)
            cache[key] = (R, t, Q, tri, bary, d <= 2.0)
            if disk:
                np.savez(disk, R=R, t=t, Q=Q, tri=tri, bary=bary, inside=d <= 2.0)
        R, t, Q, tri, bary, inside = cache[key]
        res = {}
        for e in [e for e in truth["poses"] if e != "neutral"]:
            if e not in g["targets"]:
                continue
            if e not in gt:
                Vge, _ = read_obj(os.path.join(sd, "gt", f"{e}.gt.obj"))
                Pk = truth["poses"][e]
                gt[e] = (Vge, np.array(Pk["R"]), np.array(Pk["t"]))
            Vge, Rk, tk = gt[e]
            Y = (Vge[Fg[tri]] * bary[:, :, None]).sum(1)
            true_d = ((Y - tk) @ Rk) @ R0.T + t0 - Q
            rig_d = (g["targets"][e] * m_to_subject) @ R.T
            err = np.linalg.norm(rig_d - true_d, axis=1)[inside]
            res[e] = {"error": stats(err), "true_size": stats(np.linalg.norm(true_d, axis=1)[inside]),
                      "roughness": round(float(laplacian_norm(g["F"], len(V), rig_d)[inside].mean()), 4),
                      "true_roughness": round(float(laplacian_norm(g["F"], len(V), true_d)[inside].mean()), 4)}
        out[rig] = res
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
