"""Proposes facerig-48 landmark vertices on a face mesh by fitting a face whose landmarks are known.

usage: fit_landmarks.py SOURCE_MESH SOURCE_LANDMARKS.json TARGET_MESH OUT.json [--preview OUT.png]
                        [--fix name=vertex,...] [--landmarks OUT.landmarks.json]

SOURCE_LANDMARKS.json has "landmark_vertices" (name: vertex id on SOURCE_MESH), as
../shared/data/ict/facerig48.json does. Both meshes must face +z with +y up (facerig convert
--axes re-orients one that does not). The source is scaled, rotated and moved onto the target
by a trimmed similarity ICP (every target point pulls to its closest source point, so a full
head as source fits a face-only target), started from the nose tips (the frontmost points).
Each landmark then goes to the target vertex nearest its fitted position. --fix overrides
some by hand after looking at the preview (a front and a side view with the points numbered).
Writes {"landmark_vertices": {...}} in the template's order, and prints the fit residual;
--landmarks also writes a facerig-48 landmark file (those vertices' positions) for commands
that take one (facerig correspond, facerig transfer).
"""
import json, os, sys
import numpy as np
from scipy.spatial import cKDTree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "tools", "eval"))
import meshio

NAMES = json.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "template",
                                    "facerig48-template.json")))["vertex_names"]


def similarity(P, Q):
    mp, mq = P.mean(0), Q.mean(0)
    A, B = P - mp, Q - mq
    U, S, Vt = np.linalg.svd(A.T @ B)
    D = np.diag([1, 1, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    s = (S * np.diag(D)).sum() / (A ** 2).sum()
    return s, R, mq - s * R @ mp


def main():
    args = sys.argv[1:]
    preview = fix = lm_out = None
    if "--landmarks" in args:
        i = args.index("--landmarks"); lm_out = args[i + 1]; del args[i:i + 2]
    if "--preview" in args:
        i = args.index("--preview"); preview = args[i + 1]; del args[i:i + 2]
    if "--fix" in args:
        i = args.index("--fix"); fix = args[i + 1]; del args[i:i + 2]
    src_mesh, src_lm, tgt_mesh, out = args
    S = meshio.read_mesh(src_mesh)[0]
    T, TF = meshio.read_mesh(tgt_mesh)[:2]
    lmv = json.load(open(src_lm))["landmark_vertices"]
    L = np.array([S[lmv[n]] for n in NAMES])
    # Start: scale from face heights is unknown, so from the nose tips and a scale search.
    tip_s, tip_t = S[np.argmax(S[:, 2])], T[np.argmax(T[:, 2])]
    src_tree = cKDTree(S)
    best = None
    for s0 in np.geomspace(1e-3, 1e3, 61):
        # source x -> s R x + t; evaluate how well target points sit on it
        t0 = tip_t - s0 * tip_s
        d, _ = src_tree.query((T - t0) / s0)
        score = np.median(d * s0)
        if best is None or score < best[0]:
            best = (score, s0)
    s, R, t = best[1], np.eye(3), tip_t - best[1] * tip_s
    for it in range(80):
        X = (T - t) @ R / s                       # target in source frame
        d, j = src_tree.query(X)
        keep = d <= np.percentile(d, 80)
        s2, R2, t2 = similarity(S[j[keep]], X[keep])  # source -> X, then map back
        # compose: source -> s R (s2 R2 x + t2) + t
        s, R, t = s * s2, R @ R2, s * R @ t2 + t
    Xs = s * S @ R.T + t
    d, _ = cKDTree(Xs).query(T)
    fitted = s * L @ R.T + t
    _, ids = cKDTree(T).query(fitted)
    result = {n: int(v) for n, v in zip(NAMES, ids)}
    if fix:
        for item in fix.split(","):
            n, v = item.split("="); assert n in result, n; result[n] = int(v)
    print(f"similarity fit: scale {s:.4f}, target-to-source distance median {np.median(d):.2f}, p90 {np.percentile(d, 90):.2f}")
    print("landmark to its nearest target vertex (distance):",
          ", ".join(f"{n} {np.linalg.norm(T[result[n]] - f):.1f}" for n, f in zip(NAMES, fitted)))
    json.dump({"landmark_vertices": result}, open(out, "w"), indent=1)
    if lm_out:
        json.dump({"convention": "facerig-48",
                   "landmarks": {n: [float(c) for c in T[result[n]]] for n in NAMES}}, open(lm_out, "w"), indent=1)
    if preview:
        import matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot as plt
        n = np.cross(T[TF[:, 1]] - T[TF[:, 0]], T[TF[:, 2]] - T[TF[:, 0]])
        N = np.zeros_like(T)
        for k in range(3): np.add.at(N, TF[:, k], n)
        N /= np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-12)
        fig, axs = plt.subplots(1, 2, figsize=(20, 12), gridspec_kw={"width_ratios": [3, 2]})
        P = np.array([T[result[k]] for k in NAMES])
        for ax, (a, b, depth, light) in zip(axs, [(0, 1, 2, N[:, 2]), (2, 1, 0, N[:, 0] * -1)]):
            o = np.argsort(T[:, depth] * (1 if depth == 2 else -1))
            ax.scatter(T[o, a], T[o, b], c=np.clip(light[o], 0, 1) ** 3, cmap="gray", s=9, vmin=0, vmax=1)
            ax.scatter(P[:, a], P[:, b], c="red", s=25)
            for i, p in enumerate(P):
                ax.annotate(str(i), (p[a], p[b]), color="blue", fontsize=11, xytext=(3, 3), textcoords="offset points")
            ax.set_aspect("equal"); ax.axis("off")
        fig.savefig(preview, dpi=70, bbox_inches="tight")


main()
