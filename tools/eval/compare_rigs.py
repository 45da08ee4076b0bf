#!/usr/bin/python3
"""Two rigs of the same scans in template topology (one from given landmarks, one from
detected ones): per shape, how far apart their displacements are (mean and 95th percentile of
|M_a - M_b| over the vertices, mm: a GLB holds metres) beside the size of the first's (mean |M_a|).
usage: compare_rigs.py A.glb B.glb [--json]"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'shared', 'tools', 'eval'))
import meshio  # noqa: E402  (../shared/tools/eval: the checks' own GLB reader)

a, b = meshio.read_glb(sys.argv[1]), meshio.read_glb(sys.argv[2])
for g in (a, b):  # metres -> mm
    g['V'] = g['V'] * 1000
    g['targets'] = {k: v * 1000 for k, v in g['targets'].items()}
if a['V'].shape != b['V'].shape:
    sys.exit(f'{sys.argv[1]} and {sys.argv[2]}: not the same topology')
out = {'neutral_mean': float(np.linalg.norm(a['V'] - b['V'], axis=1).mean()), 'shapes': {}}
for name, Ma in a['targets'].items():
    if name not in b['targets']:
        continue
    d = np.linalg.norm(Ma - b['targets'][name], axis=1)
    out['shapes'][name] = {'mean': float(d.mean()), 'p95': float(np.percentile(d, 95)),
                           'size': float(np.linalg.norm(Ma, axis=1).mean())}
if '--json' in sys.argv:
    print(json.dumps(out))
else:
    print(f"neutrals {out['neutral_mean']:.2f} mm apart (mean)")
    for n, s in out['shapes'].items():
        print(f"{n:10s} {s['mean']:.2f} mm mean, {s['p95']:.2f} p95 (the shape itself: {s['size']:.2f} mean)")
