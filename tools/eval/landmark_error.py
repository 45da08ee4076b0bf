#!/usr/bin/python3
"""Detected landmarks against sim-dev's truth: per-point distance (mm) to
gt/<expr>.landmarks.gt.json's landmarks_material_snapped.
usage: landmark_error.py DETECTED.json GT.landmarks.gt.json [--json]"""
import json, sys
import numpy as np

det = json.load(open(sys.argv[1]))['landmarks']
gt = json.load(open(sys.argv[2]))['landmarks_material_snapped']
names = list(gt)
d = np.array([np.linalg.norm(np.subtract(det[n], gt[n])) for n in names])
out = {'mean': float(d.mean()), 'p95': float(np.percentile(d, 95)), 'max': float(d.max()),
       'worst': names[int(d.argmax())], 'per_point': {n: round(float(x), 3) for n, x in zip(names, d)}}
if '--json' in sys.argv:
    print(json.dumps(out))
else:
    print(f"mean {out['mean']:.2f} mm, p95 {out['p95']:.2f}, max {out['max']:.2f} ({out['worst']})")
