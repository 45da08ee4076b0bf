"""A rig whose shapes are a simulated subject's true displacements: for judging what transfer
itself adds, apart from the base rig's own error.

usage: oracle_rig.py SUBJECT_DIR RIG.glb OUT.glb
Takes RIG.glb (a `facerig build` of the subject) and replaces each morph target by the true
displacement of the same point of the face (as ../shared/tools/eval/eval_rig.py samples it:
the rig neutral aligned rigidly to the true neutral, closest points, the truth's barycentric
point carried into each expression and back into the neutral's frame), in the rig's frame.
Vertices farther than 2 mm from the true surface keep the rig's own displacement. The GLB's
bytes are patched in place, so everything else (names, texture, metadata) stays as written.
"""
import json, os, struct, sys
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import transfer_eval as te  # noqa: E402  (its alignment and reading, one copy)


def main():
    sd, rig, out = sys.argv[1:4]
    truth = json.load(open(os.path.join(sd, "gt", "truth.json")))
    units = json.load(open(os.path.join(sd, "subject.json"))).get("units", "mm")
    m_to_subject = {"m": 1.0, "dm": 10.0, "cm": 100.0, "mm": 1000.0}[units]
    Vg0, Fg = te.read_obj(os.path.join(sd, "gt", "neutral.gt.obj"))
    cp = te.ClosestPoint(Vg0, Fg)
    data = bytearray(open(rig, "rb").read())
    g = te.meshio.read_glb(rig)
    js = g["gltf"]
    V = g["V"] * m_to_subject
    R, t = te.align(V, Vg0, cp)
    Q, tri, bary, d = cp.query(V @ R.T + t)
    inside = d <= 2.0
    R0, t0 = np.array(truth["poses"]["neutral"]["R"]), np.array(truth["poses"]["neutral"]["t"])
    # where the BIN chunk starts: after the header and the JSON chunk
    jlen = struct.unpack_from("<I", data, 12)[0]
    bin_start = 12 + 8 + jlen + 8
    prim = js["meshes"][0]["primitives"][0]
    names = js["meshes"][0]["extras"]["targetNames"]
    for k, tg in enumerate(prim["targets"]):
        e = names[k]
        if e not in truth["poses"] or e == "neutral":
            continue
        Vge, _ = te.read_obj(os.path.join(sd, "gt", f"{e}.gt.obj"))
        Rk, tk = np.array(truth["poses"][e]["R"]), np.array(truth["poses"][e]["t"])
        Y = (Vge[Fg[tri]] * bary[:, :, None]).sum(1)
        true_d = ((Y - tk) @ Rk) @ R0.T + t0 - Q
        D = g["targets"][e] * m_to_subject
        D[inside] = true_d[inside] @ R   # back into the rig's frame (rig_d = D R^T)
        a = js["accessors"][tg["POSITION"]]
        bv = js["bufferViews"][a["bufferView"]]
        assert a["componentType"] == 5126 and a["type"] == "VEC3" and bv.get("byteStride", 12) == 12
        off = bin_start + bv.get("byteOffset", 0) + a.get("byteOffset", 0)
        buf = (D / m_to_subject).astype("<f4").tobytes()
        data[off:off + len(buf)] = buf
        a["min"], a["max"] = (D / m_to_subject).min(0).tolist(), (D / m_to_subject).max(0).tolist()
    # min/max changed: rewrite the JSON chunk (same length, padded with spaces, or fail)
    text = json.dumps(js, separators=(",", ":")).encode()
    if len(text) > jlen:
        # round the bounds to shorten
        for a in js["accessors"]:
            for kk in ("min", "max"):
                if kk in a: a[kk] = [float(f"{x:.6g}") for x in a[kk]]
        text = json.dumps(js, separators=(",", ":")).encode()
    assert len(text) <= jlen, "the new JSON chunk does not fit"
    data[20:20 + jlen] = text + b" " * (jlen - len(text))
    open(out, "wb").write(bytes(data))


main()
