#!/usr/bin/python3
"""The best face a model can give for a sim-dev photo: the truth's own identity coefficients
(as many as the model has modes) applied to a facerig model GLB (mean + one-deviation modes).
usage: oracle_face.py MODEL.glb TRUTH.json OUT.obj   (prints how many coefficients it used)"""
import json, struct, sys
import numpy as np


def read_glb(path):
    """Base positions, morph-target displacements and triangles of the first primitive (mm)."""
    b = open(path, 'rb').read()
    n = struct.unpack('<I', b[12:16])[0]
    j = json.loads(b[20:20 + n])
    bin0 = 20 + n + 8

    def floats(i):
        a = j['accessors'][i]
        v = j['bufferViews'][a['bufferView']]
        o = bin0 + v.get('byteOffset', 0) + a.get('byteOffset', 0)
        return np.frombuffer(b, '<f4', a['count'] * 3, o).reshape(-1, 3).astype(float)

    p = j['meshes'][0]['primitives'][0]
    ia = j['accessors'][p['indices']]
    iv = j['bufferViews'][ia['bufferView']]
    F = np.frombuffer(b, {5125: '<u4', 5123: '<u2'}[ia['componentType']], ia['count'],
                      bin0 + iv.get('byteOffset', 0) + ia.get('byteOffset', 0)).reshape(-1, 3)
    return floats(p['attributes']['POSITION']) * 1000, [floats(t['POSITION']) * 1000 for t in p.get('targets', [])], F


V, modes, F = read_glb(sys.argv[1])
c = json.load(open(sys.argv[2]))['identity']['coefficients']
k = min(len(c), len(modes))
X = V + sum(c[i] * modes[i] for i in range(k))
with open(sys.argv[3], 'w') as f:
    f.writelines('v %f %f %f\n' % tuple(v) for v in X)
    f.writelines('f %d %d %d\n' % tuple(t) for t in F + 1)
print(k)
