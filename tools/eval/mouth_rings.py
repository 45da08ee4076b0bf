"""Drift by ring around the mouth opening: which lip the template's rings next to the opening
follow, against the truth (how the lip-seam finding of docs/correspondence.md was measured).

usage: mouth_rings.py SUBJECT_DIR RESULT_DIR EXPRESSION [RINGS]
For rings 0..RINGS-1 (template edges from the upper and the lower half of the mouth's border
loop; each vertex to the nearer half) prints the vertex count, how many move like the other lip
in the truth (their true displacement's length nearer the other lip's inner points'), and the
mean drift (as scansim.py eval-correspondence computes it).
"""
import json, os, sys
from collections import Counter, deque
import numpy as np
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "shared", "tools", "scansim"))
import scansim, simcore  # noqa: E402


def main():
    sd, rd, e = sys.argv[1:4]
    rings = int(sys.argv[4]) if len(sys.argv) > 4 else 4
    truth = json.load(open(os.path.join(sd, "gt", "truth.json")))
    res0, F = scansim.read_mesh(scansim.find_result(rd, "neutral"))[:2]
    rese = scansim.read_mesh(scansim.find_result(rd, e))[0]
    Vg0, Fg = scansim.read_mesh(scansim.gt_mesh_path(sd, "neutral", truth))
    Vge, _ = scansim.read_mesh(scansim.gt_mesh_path(sd, e, truth))
    _, t0, b0, d0 = simcore.ClosestPoint(Vg0, Fg).query(res0)
    target = (Vge[Fg[t0]] * b0[:, :, None]).sum(1)
    P0, Pk = truth["poses"]["neutral"], truth["poses"][e]
    R0, tt0, Rk, tk = [np.array(x) for x in (P0["R"], P0["t"], Pk["R"], Pk["t"])]
    true_d = (((target - tk) @ Rk) @ R0.T + tt0) - (Vg0[Fg[t0]] * b0[:, :, None]).sum(1)
    n = len(res0)
    adj = [[] for _ in range(n)]
    edges = Counter()
    for a, b, c in F:
        for u, v in ((a, b), (b, c), (c, a)):
            adj[u].append(v); adj[v].append(u); edges[(min(u, v), max(u, v))] += 1
    border = {}
    for (u, v), k in edges.items():
        if k == 1:
            border.setdefault(u, []).append(v); border.setdefault(v, []).append(u)
    # The mouth's border loop through landmark 14 (mouth_corner_r), split at 18 (mouth_corner_l).
    loop, prev = [14], None
    while True:
        nxt = [w for w in border[loop[-1]] if w != prev][0]
        if nxt == 14:
            break
        prev = loop[-1]
        loop.append(nxt)
    half_a, half_b = loop[:loop.index(18) + 1], loop[loop.index(18):] + [14]
    upper, lower = (half_a, half_b) if 16 in half_a else (half_b, half_a)

    def hops(sources):
        d = np.full(n, 1 << 30)
        q = deque(sources)
        d[sources] = 0
        while q:
            u = q.popleft()
            for w in adj[u]:
                if d[w] > d[u] + 1:
                    d[w] = d[u] + 1; q.append(w)
        return d

    du, dl = hops(upper), hops(lower)
    size = np.linalg.norm(true_d, axis=1)
    tu, tl = size[[15, 16, 17]].mean(), size[[19, 20, 21]].mean()
    drift = np.linalg.norm(rese - target, axis=1)
    print(f"{e}: true displacement of the upper inner lip points {tu:.1f} mm, the lower {tl:.1f} mm")
    for ring in range(rings):
        for name, mine, other, own, far in (("upper", du, dl, tu, tl), ("lower", dl, du, tl, tu)):
            m = (mine == ring) & (mine < other) & (d0 < 3)
            wrong = m & (np.abs(size - far) < np.abs(size - own))
            print(f"  ring {ring} {name}: {m.sum():4d} vertices, {wrong.sum():4d} move like the other lip, "
                  f"drift mean {drift[m].mean():.2f} mm")


main()
