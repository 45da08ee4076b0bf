#!/usr/bin/python3
"""A sim-dev scan turned (and optionally holed) for the detection's robustness checks, with its
ground-truth landmarks turned the same way.

usage: rotate_scan.py SCAN.ply GT.landmarks.gt.json OUT.ply OUT.gt.json
         [--yaw DEG] [--pitch DEG] [--roll DEG] [--hole NAME:RADIUS_MM ...]

The scan turns about the centroid of its true landmarks: yaw about the camera's y (up) axis,
pitch about x, roll about z (sim-dev's camera frame), in that order. A hole removes every
triangle with a corner within RADIUS_MM of the named true landmark (its vertices stay, unused);
a true point left off the scan is snapped to the nearest scan vertex left, as sim-dev snaps
points the scanner missed. The scan's texture is copied beside OUT.ply."""
import json
import os
import shutil
import sys

import numpy as np


def read_ply(path):
    data = open(path, 'rb').read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    header = data[:end].decode('ascii').splitlines()
    props, n_vertex, n_face = [], 0, 0
    for line in header:
        w = line.split()
        if w[:2] == ['element', 'vertex']:
            n_vertex = int(w[2])
        elif w[:2] == ['element', 'face']:
            n_face = int(w[2])
        elif w[:1] == ['property'] and n_face == 0:
            if w[1] != 'float':
                sys.exit(f'{path}: vertex property {" ".join(w[1:])}: only float ones (sim-dev\'s format) are handled')
            props.append(w[2])
    if 'binary_little_endian' not in ' '.join(header):
        sys.exit(f'{path}: only binary little-endian PLY (sim-dev\'s format) is handled')
    vdt = np.dtype([(p, '<f4') for p in props])
    vertices = np.frombuffer(data, vdt, n_vertex, end).copy()
    fdt = np.dtype([('n', 'u1'), ('v', '<i4', 3)])
    faces = np.frombuffer(data, fdt, n_face, end + n_vertex * vdt.itemsize).copy()
    if np.any(faces['n'] != 3):
        sys.exit(f'{path}: only triangles are handled')
    return header, vertices, faces


def write_ply(path, header, vertices, faces):
    out = []
    for line in header:
        if line.startswith('element face'):
            line = f'element face {len(faces)}'
        out.append(line)
    with open(path, 'wb') as f:
        f.write(('\n'.join(out) + '\n').encode('ascii'))
        f.write(vertices.tobytes())
        f.write(faces.tobytes())


def rotation(yaw, pitch, roll):
    y, p, r = np.radians([yaw, pitch, roll])
    Ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    Rx = np.array([[1, 0, 0], [0, np.cos(p), -np.sin(p)], [0, np.sin(p), np.cos(p)]])
    Rz = np.array([[np.cos(r), -np.sin(r), 0], [np.sin(r), np.cos(r), 0], [0, 0, 1]])
    return Rz @ Rx @ Ry


def main(argv):
    if len(argv) < 5:
        sys.exit(__doc__)
    scan, gt_path, out_ply, out_gt = argv[1:5]
    opts = {'--yaw': 0.0, '--pitch': 0.0, '--roll': 0.0}
    holes = []
    i = 5
    while i < len(argv):
        if argv[i] in opts:
            opts[argv[i]] = float(argv[i + 1])
        elif argv[i] == '--hole':
            name, radius = argv[i + 1].split(':')
            holes.append((name, float(radius)))
        else:
            sys.exit(f'unknown option {argv[i]}\n{__doc__}')
        i += 2
    header, vertices, faces = read_ply(scan)
    gt = json.load(open(gt_path))
    truth = {k: np.array(v, float) for k, v in gt['landmarks_material_snapped'].items()}
    P = np.stack([vertices['x'], vertices['y'], vertices['z']], 1).astype(float)
    for name, radius in holes:
        if name not in truth:
            sys.exit(f'{gt_path}: no landmark {name}')
        near = np.linalg.norm(P - truth[name], axis=1) < radius
        faces = faces[~near[faces['v']].any(1)]
    if holes:
        used = P[np.unique(faces['v'])]
        for k, v in truth.items():
            d = np.linalg.norm(used - v, axis=1)
            if d.min() > 1.0:
                truth[k] = used[d.argmin()]
    centre = np.mean(list(truth.values()), 0)
    R = rotation(opts['--yaw'], opts['--pitch'], opts['--roll'])
    P = (P - centre) @ R.T + centre
    vertices['x'], vertices['y'], vertices['z'] = P[:, 0], P[:, 1], P[:, 2]
    write_ply(out_ply, header, vertices, faces)
    for line in header:
        if line.startswith('comment TextureFile'):
            name = line.split(maxsplit=2)[2]
            src = os.path.join(os.path.dirname(scan), name)
            if os.path.exists(src):
                shutil.copyfile(src, os.path.join(os.path.dirname(os.path.abspath(out_ply)), name))
    turned = {k: ((v - centre) @ R.T + centre).tolist() for k, v in truth.items()}
    json.dump({'landmarks_material_snapped': turned, 'rotation': R.tolist(), 'about': centre.tolist(),
               'holes': [{'at': n, 'radius_mm': r} for n, r in holes], 'from': gt_path}, open(out_gt, 'w'), indent=1)


if __name__ == '__main__':
    main(sys.argv)
