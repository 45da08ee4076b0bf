#!/usr/bin/env python3
"""Design the facerig-48 template: 74 triangles over the 48 landmarks.

Writes data/template/facerig48-template.json, docs/template.png (ICT mean face) and
docs/template-sfm.png (SFM mean face), and prints the checks and quality figures.

The mean-face positions are read at run time from ../shared/data (relative to the project
root); nothing of them is stored in the repository.  Run from anywhere:

    python3 tools/template_design.py [--shared PATH] [--no-png]

Needs numpy, and matplotlib for the pictures (Debian: python3-numpy, python3-matplotlib).

How the template is built
  1. The subject's right half and the midline are listed by hand (RIGHT_AND_MIDLINE), feature
     by feature; the left half is their mirror image (names _r <-> _l), so the template is
     bilaterally symmetric.
  2. Every triangle is oriented counter-clockwise in the frontal (x, y) projection of the ICT
     mean face (+x subject's left, +y up, viewer at +z).
  3. Edges that are not feature edges (RIGHT_AND_MIDLINE_CONSTRAINTS, mirrored) or loop edges are flipped, a mirror
     pair at a time, while that raises the smallest angle of the affected triangles on both
     mean faces (a constrained-Delaunay-like clean-up that keeps the symmetry).
  4. The checks below must all pass, or nothing is written.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

NAMES = [
    "contour_r1", "contour_r2", "contour_r3", "contour_r4", "chin", "contour_l4", "contour_l3",
    "contour_l2", "contour_l1", "temple_l", "forehead_l", "forehead_c", "forehead_r", "temple_r",
    "mouth_corner_r", "lip_upper_inner_r", "lip_upper_inner_c", "lip_upper_inner_l",
    "mouth_corner_l", "lip_lower_inner_l", "lip_lower_inner_c", "lip_lower_inner_r",
    "brow_outer_r", "brow_mid_r", "brow_inner_r", "brow_inner_l", "brow_mid_l", "brow_outer_l",
    "eye_outer_r", "eye_upper_r", "eye_inner_r", "eye_lower_r",
    "eye_inner_l", "eye_upper_l", "eye_outer_l", "eye_lower_l",
    "nose_bridge", "nose_tip", "nostril_r", "subnasale", "nostril_l",
    "lip_upper_outer_r", "lip_upper_outer_l", "lip_lower_outer_l", "lip_lower_outer_r",
    "cheek_r", "cheek_l", "mentolabial",
]
IDX = {n: i for i, n in enumerate(NAMES)}
OUTER_LOOP = list(range(0, 14))
MOUTH_LOOP = list(range(14, 22))


def mirror_name(n):
    """contour_r1 <-> contour_l1, brow_mid_r <-> brow_mid_l, ...; midline names stay."""
    swap = {"r": "l", "l": "r"}
    parts = n.split("_")
    for i, p in enumerate(parts):
        if p[:1] in swap and (len(p) == 1 or p[1:].isdigit()):
            parts[i] = swap[p[0]] + p[1:]
    return "_".join(parts)


MIRROR = [IDX[mirror_name(n)] for n in NAMES]


def T(*names):
    return tuple(IDX[n] for n in names)


# The subject's right half and the midline, by feature.  A triangle that contains a
# midline vertex and a mirror pair is its own mirror image (listed once).
RIGHT_AND_MIDLINE = [
    # forehead, between the hairline points and the brow chain
    T("temple_r", "brow_outer_r", "brow_mid_r"),
    T("temple_r", "brow_mid_r", "forehead_r"),
    T("forehead_r", "brow_mid_r", "brow_inner_r"),
    T("forehead_r", "brow_inner_r", "forehead_c"),
    T("forehead_c", "brow_inner_r", "brow_inner_l"),          # midline
    T("brow_inner_r", "brow_inner_l", "nose_bridge"),         # midline (glabella)
    # temple and the ring around the eye
    T("temple_r", "contour_r1", "brow_outer_r"),
    T("contour_r1", "eye_outer_r", "brow_outer_r"),
    T("brow_outer_r", "eye_outer_r", "eye_upper_r"),
    T("brow_outer_r", "eye_upper_r", "brow_mid_r"),
    T("brow_mid_r", "eye_upper_r", "brow_inner_r"),
    T("eye_upper_r", "eye_inner_r", "brow_inner_r"),
    T("eye_inner_r", "nose_bridge", "brow_inner_r"),
    # the eye itself: two triangles across the lid opening (upper-lower diagonal)
    T("eye_outer_r", "eye_lower_r", "eye_upper_r"),
    T("eye_lower_r", "eye_inner_r", "eye_upper_r"),
    # side of the nose, under the eye, cheek
    T("eye_inner_r", "nose_tip", "nose_bridge"),
    T("eye_inner_r", "nostril_r", "nose_tip"),
    T("eye_lower_r", "nostril_r", "eye_inner_r"),
    T("eye_lower_r", "cheek_r", "nostril_r"),
    T("eye_outer_r", "cheek_r", "eye_lower_r"),
    T("contour_r1", "cheek_r", "eye_outer_r"),
    T("contour_r1", "contour_r2", "cheek_r"),
    # under the nose
    T("nostril_r", "subnasale", "nose_tip"),
    T("nostril_r", "lip_upper_outer_r", "subnasale"),
    T("subnasale", "lip_upper_outer_r", "lip_upper_outer_l"),  # midline (philtrum)
    T("nostril_r", "mouth_corner_r", "lip_upper_outer_r"),
    # upper lip (outer lip line to the inner lip line)
    T("mouth_corner_r", "lip_upper_inner_r", "lip_upper_outer_r"),
    T("lip_upper_inner_r", "lip_upper_inner_c", "lip_upper_outer_r"),
    T("lip_upper_inner_c", "lip_upper_outer_l", "lip_upper_outer_r"),  # midline
    # cheek down to the nasolabial fold and the jaw
    T("cheek_r", "mouth_corner_r", "nostril_r"),
    T("contour_r2", "contour_r3", "cheek_r"),
    T("cheek_r", "contour_r3", "mouth_corner_r"),
    T("contour_r3", "contour_r4", "mouth_corner_r"),
    T("contour_r4", "lip_lower_outer_r", "mouth_corner_r"),
    T("contour_r4", "mentolabial", "lip_lower_outer_r"),
    T("contour_r4", "chin", "mentolabial"),
    # lower lip
    T("mouth_corner_r", "lip_lower_outer_r", "lip_lower_inner_r"),
    T("lip_lower_inner_r", "lip_lower_outer_r", "lip_lower_inner_c"),
    T("lip_lower_inner_c", "lip_lower_outer_r", "lip_lower_outer_l"),  # midline
    T("mentolabial", "lip_lower_outer_l", "lip_lower_outer_r"),        # midline
]


def E(a, b):
    return tuple(sorted((IDX[a], IDX[b])))


# Feature edges, right half and midline (the left half is mirrored).
RIGHT_AND_MIDLINE_CONSTRAINTS = [
    # eyelids: the lid loop, and the diagonal that splits the eye into two triangles
    E("eye_outer_r", "eye_upper_r"), E("eye_upper_r", "eye_inner_r"),
    E("eye_inner_r", "eye_lower_r"), E("eye_lower_r", "eye_outer_r"),
    E("eye_upper_r", "eye_lower_r"),
    # brow chain
    E("brow_outer_r", "brow_mid_r"), E("brow_mid_r", "brow_inner_r"),
    # nose: bridge line, inner eye corner to the bridge, tip to nostrils, nostril line
    E("nose_bridge", "nose_tip"), E("eye_inner_r", "nose_bridge"),
    E("nose_tip", "nostril_r"), E("nostril_r", "subnasale"),
    # philtrum
    E("subnasale", "lip_upper_outer_r"),
    # outer lip line around the mouth loop
    E("mouth_corner_r", "lip_upper_outer_r"), E("lip_upper_outer_r", "lip_upper_outer_l"),
    E("mouth_corner_r", "lip_lower_outer_r"), E("lip_lower_outer_r", "lip_lower_outer_l"),
    # nasolabial fold
    E("nostril_r", "mouth_corner_r"),
    # cheek: under the lower lid, to the nostril and to the mouth corner
    E("eye_lower_r", "cheek_r"), E("cheek_r", "nostril_r"), E("cheek_r", "mouth_corner_r"),
    # mentolabial sulcus under the lower lip, down to the chin
    E("lip_lower_outer_r", "mentolabial"), E("mentolabial", "chin"),
]


def mirrored(items):
    out = []
    for it in items:
        for t in (it, tuple(MIRROR[v] for v in it)):
            key = tuple(sorted(t))
            if key not in {tuple(sorted(o)) for o in out}:
                out.append(t)
    return out


# ---------------------------------------------------------------------------------------------
# geometry helpers


def signed_area(P, t):
    a, b, c = (P[v, :2] for v in t)
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def angles(P, t):
    """Interior angles (degrees) of triangle t with positions P (2D or 3D rows)."""
    p = [P[v] for v in t]
    out = []
    for i in range(3):
        u, w = p[(i + 1) % 3] - p[i], p[(i + 2) % 3] - p[i]
        c = np.dot(u, w) / (np.linalg.norm(u) * np.linalg.norm(w))
        out.append(math.degrees(math.acos(max(-1.0, min(1.0, c)))))
    return out


def aspect(P, t):
    """Circumradius / (2 * inradius): 1 for an equilateral triangle, grows as it degenerates."""
    p = [P[v] for v in t]
    a, b, c = (np.linalg.norm(p[(i + 1) % 3] - p[(i + 2) % 3]) for i in range(3))
    s = 0.5 * (a + b + c)
    area = math.sqrt(max(s * (s - a) * (s - b) * (s - c), 0.0))
    if area == 0.0:
        return math.inf
    R = a * b * c / (4 * area)
    r = area / s
    return R / (2 * r)


def polygon_area(Q):
    """Signed area (shoelace): > 0 for a counter-clockwise loop."""
    x, y = Q[:, 0], Q[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def orient_ccw(P2, t):
    return t if signed_area(P2, t) > 0 else (t[0], t[2], t[1])


def edges_of(tris):
    out = {}
    for f, t in enumerate(tris):
        for i in range(3):
            e = tuple(sorted((t[i], t[(i + 1) % 3])))
            out.setdefault(e, []).append(f)
    return out


def loop_edges(loop):
    return {tuple(sorted((loop[i], loop[(i + 1) % len(loop)]))) for i in range(len(loop))}


# ---------------------------------------------------------------------------------------------
# symmetric edge flips


def flip(tris, e):
    """Replaces the two triangles on interior edge e = (a, b) by the two on the other
    diagonal (c, d); returns the new list and (c, d).  Orientation is restored by the caller."""
    fs = edges_of(tris)[e]
    assert len(fs) == 2
    a, b = e
    c = next(v for v in tris[fs[0]] if v not in e)
    d = next(v for v in tris[fs[1]] if v not in e)
    new = [tris[k] for k in range(len(tris)) if k not in fs]
    return new + [(a, d, c), (b, c, d)], (c, d)


def local_quality(faces2d, tris):
    return min(min(angles(P, t)) for P in faces2d for t in tris)


def improve_by_flips(tris, fixed, faces2d, log):
    tris = [orient_ccw(faces2d[0], t) for t in tris]
    changed = True
    while changed:
        changed = False
        emap = edges_of(tris)
        for e in sorted(emap):
            if e in fixed or len(emap[e]) != 2:
                continue
            me = tuple(sorted(MIRROR[v] for v in e))
            pair = [e] if me == e else [e, me]
            if len(pair) == 2 and set(emap[e]) & set(emap[me]):
                continue  # the two quads share a (midline) triangle: no symmetric flip
            cand = list(tris)
            old_tris, new_tris, new_edges = [], [], []
            ok = True
            for ee in pair:
                em = edges_of(cand)
                if ee not in em or len(em[ee]) != 2:
                    ok = False
                    break
                old_tris += [cand[k] for k in em[ee]]
                cand, ne = flip(cand, ee)
                cand = [orient_ccw(faces2d[0], t) for t in cand]
                new_edges.append(tuple(sorted(ne)))
            if not ok:
                continue
            if any(ne in edges_of(tris) for ne in new_edges):
                continue  # the other diagonal already exists elsewhere: not a valid flip
            em = edges_of(cand)
            new_tris = [cand[k] for ne in new_edges for k in em[ne]]
            # the new triangles must be positive on every face (convex quads)
            if any(signed_area(P, t) <= 0 for P in faces2d for t in new_tris):
                continue
            if local_quality(faces2d, new_tris) > local_quality(faces2d, old_tris) + 1e-9:
                log.append("flip %s -> %s" % (
                    ", ".join("%s-%s" % (NAMES[a], NAMES[b]) for a, b in pair),
                    ", ".join("%s-%s" % (NAMES[a], NAMES[b]) for a, b in new_edges)))
                tris = cand
                changed = True
                break
    return tris


# ---------------------------------------------------------------------------------------------
# checks


def check_topology(tris):
    problems = []
    if len(tris) != 74:
        problems.append("%d triangles, expected 74" % len(tris))
    used = {v for t in tris for v in t}
    if used != set(range(48)):
        problems.append("vertices used: %d of 48" % len(used))
    directed = {}
    for t in tris:
        for i in range(3):
            d = (t[i], t[(i + 1) % 3])
            directed[d] = directed.get(d, 0) + 1
    if any(n > 1 for n in directed.values()):
        problems.append("a directed edge repeats (inconsistent orientation / non-manifold)")
    emap = edges_of(tris)
    if len(emap) != 122:
        problems.append("%d edges, expected 122" % len(emap))
    boundary = {e for e, fs in emap.items() if len(fs) == 1}
    if any(len(fs) > 2 for fs in emap.values()):
        problems.append("an edge is in more than two triangles")
    if boundary != loop_edges(OUTER_LOOP) | loop_edges(MOUTH_LOOP):
        problems.append("boundary edges are not exactly the 22 loop edges")
    # the boundary edges, walked, must give exactly the two loops (in the CCW-region sense:
    # outer loop forwards, mouth loop forwards too since 14..21 runs clockwise in the view)
    bdir = {d for d in directed if (d[1], d[0]) not in directed}
    for loop in (OUTER_LOOP, MOUTH_LOOP):
        want = {(loop[i], loop[(i + 1) % len(loop)]) for i in range(len(loop))}
        if not want <= bdir:
            problems.append("loop %d..%d is not a boundary walked in order" % (loop[0], loop[-1]))
    V, Ecount, F = 48, len(emap), len(tris)
    if V - Ecount + F != 0:
        problems.append("Euler characteristic %d, expected 0" % (V - Ecount + F))
    mouth = set(MOUTH_LOOP)
    for t in tris:
        if set(t) <= mouth:
            problems.append("triangle %s spans the mouth opening" % (t,))
    for e in emap:
        if set(e) <= mouth and e not in loop_edges(MOUTH_LOOP):
            problems.append("edge %s crosses the mouth opening" % (e,))
    return problems, emap


def quality(P3, tris):
    P2 = P3[:, :2]
    nz = []
    for t in tris:
        a, b, c = (P3[v] for v in t)
        n = np.cross(b - a, c - a)
        nz.append(n[2] / np.linalg.norm(n))
    return {
        "min_area_2d": min(signed_area(P2, t) for t in tris),
        "min_angle_2d": min(min(angles(P2, t)) for t in tris),
        "max_angle_2d": max(max(angles(P2, t)) for t in tris),
        "max_aspect_2d": max(aspect(P2, t) for t in tris),
        "min_angle_3d": min(min(angles(P3, t)) for t in tris),
        "max_aspect_3d": max(aspect(P3, t) for t in tris),
        "min_normal_z": min(nz),
        "worst_2d": min(tris, key=lambda t: min(angles(P2, t))),
        "worst_3d": max(tris, key=lambda t: aspect(P3, t)),
    }


# ---------------------------------------------------------------------------------------------
# pictures


def _draw_panel(ax, P, tris, constraints, names, box=None, fontsize=6.5):
    import matplotlib.pyplot as plt
    for t in tris:
        ax.add_patch(plt.Polygon(P[list(t)], closed=True, facecolor="#f3e6d8", edgecolor="none"))
    for (a, b) in edges_of(tris):
        ax.plot(P[[a, b], 0], P[[a, b], 1], color="#8c8c8c", lw=0.8, zorder=1)
    for (a, b) in constraints:
        ax.plot(P[[a, b], 0], P[[a, b], 1], color="#1f5fbf", lw=2.0, zorder=2)
    for loop, col in ((OUTER_LOOP, "#c0392b"), (MOUTH_LOOP, "#27ae60")):
        idx = loop + [loop[0]]
        ax.plot(P[idx, 0], P[idx, 1], color=col, lw=2.6, zorder=3)
    ax.scatter(P[:, 0], P[:, 1], s=14, color="black", zorder=4)
    (x0, x1), (y0, y1) = box if box else ((P[:, 0].min(), P[:, 0].max()), (P[:, 1].min(), P[:, 1].max()))
    dy = 0.015 * (y1 - y0)
    for i in range(48):
        x, y = P[i]
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            continue
        if i in (19, 20, 21):      # lower inner lip: well below (the mouth is thin), staggered
            ty = y - ((8.0 if i == 20 else 4.5) if box else 2.4) * dy
        elif i in (15, 16, 17):    # upper inner lip: well above, staggered
            ty = y + ((5.5 if i == 16 else 2.5) if box else 1.0) * dy
        elif i in (4, 31, 35, 43, 44, 47):
            ty = y - 2.0 * dy
        else:
            ty = y + dy
        ax.annotate(names[i], (x, ty), fontsize=fontsize,
                    ha="center", zorder=5, color="#222222",
                    bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.6))
    if box:
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    ax.set_aspect("equal")


def draw(P3, tris, constraints, title, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    P = P3[:, :2]
    mouth = set(MOUTH_LOOP)
    crowded = mouth | {IDX[n] for n in ("lip_upper_outer_r", "lip_upper_outer_l",
                                        "lip_lower_outer_l", "lip_lower_outer_r")}
    short = ["%d" % i if i in crowded else "%d %s" % (i, n) for i, n in enumerate(NAMES)]
    full = ["%d %s" % (i, n) for i, n in enumerate(NAMES)]
    fig = plt.figure(figsize=(11, 15), dpi=100)
    gs = fig.add_gridspec(2, 2, height_ratios=[2.6, 1.0])
    ax = fig.add_subplot(gs[0, :])
    _draw_panel(ax, P, tris, constraints, short)
    ax.set_title(title, fontsize=12)
    ax.set_xlabel("x (subject's left ->)")
    ax.set_ylabel("y (up)")
    ax.plot([], [], color="#c0392b", lw=2.6, label="outer loop 0..13")
    ax.plot([], [], color="#27ae60", lw=2.6, label="mouth loop 14..21 (hole)")
    ax.plot([], [], color="#1f5fbf", lw=2.0, label="feature (constraint) edges")
    ax.plot([], [], color="#8c8c8c", lw=0.8, label="other edges")
    ax.legend(loc="lower right", fontsize=8)
    # zooms: the right eye, and the mouth with the nose base
    h = P[IDX["nose_bridge"], 1] - P[IDX["chin"], 1]
    def zoom(sub, centre, half_w, half_h, what):
        axz = fig.add_subplot(sub)
        c = P[[IDX[n] for n in centre]].mean(axis=0)
        box = ((c[0] - half_w * h, c[0] + half_w * h), (c[1] - half_h * h, c[1] + half_h * h))
        _draw_panel(axz, P, tris, constraints, full, box=box, fontsize=7)
        axz.set_title(what, fontsize=10)
    zoom(gs[1, 0], ["eye_outer_r", "eye_inner_r"], 0.25, 0.22, "zoom: right eye (covered, 2 triangles)")
    zoom(gs[1, 1], ["mouth_corner_r", "mouth_corner_l"], 0.25, 0.22, "zoom: mouth (hole) and lips")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------


def load_face(path):
    with open(path) as f:
        lm = json.load(f)["landmarks"]
    missing = [n for n in NAMES if n not in lm]
    if missing:
        sys.exit("%s: missing %s" % (path, ", ".join(missing)))
    return np.array([lm[n] for n in NAMES], dtype=float)


def write_json(path, tris, constraints, note):
    rows = lambda xs: ",\n    ".join(json.dumps(list(x)) for x in xs)
    text = (
        "{\n"
        '  "name": "facerig48-template",\n'
        '  "version": 1,\n'
        '  "vertices": 48,\n'
        '  "vertex_names": [\n    %s\n  ],\n'
        '  "outer_loop": %s,\n'
        '  "mouth_loop": %s,\n'
        '  "triangles": [\n    %s\n  ],\n'
        '  "constraint_edges": [\n    %s\n  ],\n'
        '  "note": %s\n'
        "}\n"
    ) % (
        ",\n    ".join(json.dumps(n) for n in NAMES),
        json.dumps(OUTER_LOOP), json.dumps(MOUTH_LOOP),
        rows(tris), rows(constraints), json.dumps(note),
    )
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


NOTE = (
    "Triangles of the facerig-48 template; vertex i is landmark i of "
    "shared/design/landmarks-48.md. Counter-clockwise seen from the front (+z, frontal x-y "
    "projection with +x the subject's left). Annulus: boundary = outer_loop and mouth_loop "
    "(the mouth is a hole). Bilaterally symmetric. The eyes are covered (eye_upper-eye_lower "
    "diagonal), not holes. constraint_edges are the feature edges the design keeps (eyelids, "
    "brows, nose, lips, nasolabial folds, cheeks, mentolabial); loop edges are implied. "
    "Generated by tools/template_design.py from the ICT and SFM mean-face landmarks."
)


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--shared", default=os.path.join(root, "..", "shared", "data"))
    ap.add_argument("--no-png", action="store_true")
    args = ap.parse_args()

    faces = {}
    for key, sub in (("ICT", "ict"), ("SFM", "sfm")):
        p = os.path.join(args.shared, sub, "facerig48.json")
        if not os.path.exists(p):
            print("skipped: %s not found (nothing written)" % p)
            return 0
        faces[key] = load_face(p)
    faces2d = [faces["ICT"][:, :2], faces["SFM"][:, :2]]

    assert all(MIRROR[MIRROR[i]] == i for i in range(48))
    tris = mirrored(RIGHT_AND_MIDLINE)
    constraints = sorted({tuple(sorted(e)) for e in mirrored(RIGHT_AND_MIDLINE_CONSTRAINTS)})
    fixed = set(constraints) | loop_edges(OUTER_LOOP) | loop_edges(MOUTH_LOOP)

    tris = [orient_ccw(faces2d[0], t) for t in tris]
    problems, emap = check_topology(tris)
    if problems:
        sys.exit("hand-listed triangles: " + "; ".join(problems))
    missing = [e for e in constraints if e not in emap]
    if missing:
        sys.exit("feature edges missing: %s" % missing)
    for key, P in faces.items():
        q = quality(P, tris)
        print("hand-listed, %s: min angle %.1f deg, max aspect %.2f (2D)" %
              (key, q["min_angle_2d"], q["max_aspect_2d"]))

    log = []
    tris = improve_by_flips(tris, fixed, faces2d, log)
    for line in log:
        print("  " + line)

    # canonical order: by feature list order is lost after flips; sort for a stable file,
    # each triangle rotated so that its smallest index comes first (orientation kept)
    def canon(t):
        i = t.index(min(t))
        return (t[i], t[(i + 1) % 3], t[(i + 2) % 3])
    tris = sorted(canon(t) for t in tris)

    problems, emap = check_topology(tris)
    missing = [e for e in constraints if e not in emap]
    if missing:
        problems.append("feature edges missing: %s" % missing)
    if sorted(canon(tuple(MIRROR[v] for v in t[::-1])) for t in tris) != tris:
        problems.append("not mirror-symmetric")
    ok = True
    for key, P in faces.items():
        q = quality(P, tris)
        flipped = [t for t in tris if signed_area(P[:, :2], t) <= 0]
        # all positive and summing to the annulus' area: the triangles tile exactly the
        # region between the two loops (no overlap, nothing outside the contour)
        tiled = sum(signed_area(P[:, :2], t) for t in tris)
        annulus = polygon_area(P[OUTER_LOOP, :2]) + polygon_area(P[MOUTH_LOOP, :2])
        if abs(tiled - annulus) > 1e-9 * abs(annulus):
            problems.append("%s: triangles cover %.6g, the annulus is %.6g" % (key, tiled, annulus))
        if flipped or q["min_normal_z"] <= 0:
            problems.append("%s: %d flipped triangles" % (key, len(flipped)))
        print("%s: outer loop area %.4g (CCW), mouth loop area %.4g (CW), triangles %.4g" % (
            key, polygon_area(P[OUTER_LOOP, :2]), polygon_area(P[MOUTH_LOOP, :2]),
            sum(signed_area(P[:, :2], t) for t in tris)))
        w = q["worst_2d"]
        print("%s: min angle %.1f deg (2D) / %.1f (3D); max angle %.1f (2D); max aspect "
              "%.2f (2D) / %.2f (3D); min area %.3g; min normal_z %.2f; worst 2D %s; worst 3D %s" % (
                  key, q["min_angle_2d"], q["min_angle_3d"], q["max_angle_2d"],
                  q["max_aspect_2d"], q["max_aspect_3d"], q["min_area_2d"], q["min_normal_z"],
                  "-".join(NAMES[v] for v in w), "-".join(NAMES[v] for v in q["worst_3d"])))
    if problems:
        print("CHECKS FAILED: " + "; ".join(problems))
        return 1
    nb = sum(1 for fs in emap.values() if len(fs) == 1)
    print("checks: 48 vertices, %d triangles, %d edges (%d interior in 2 triangles, %d boundary "
          "in 1 = the two loops), Euler %d, no flipped triangle, symmetric: ok" % (
              len(tris), len(emap), len(emap) - nb, nb, 48 - len(emap) + len(tris)))

    write_json(os.path.join(root, "data", "template", "facerig48-template.json"), tris,
               constraints, NOTE)
    if not args.no_png:
        draw(faces["ICT"], tris, constraints, "facerig-48 template on the ICT mean face (frontal, cm)",
             os.path.join(root, "docs", "template.png"))
        draw(faces["SFM"], tris, constraints, "facerig-48 template on the SFM mean face (frontal, mm)",
             os.path.join(root, "docs", "template-sfm.png"))
    print("wrote data/template/facerig48-template.json%s" %
          ("" if args.no_png else ", docs/template.png, docs/template-sfm.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
