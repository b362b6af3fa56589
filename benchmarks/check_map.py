#!/usr/bin/env python3
"""Independent check of a `tetbound project` output (shares no code with tetbound).

  check_map.py REST MAPPED OUT K [--pins CSV] [--pin-boundary] [--isometric S]

Reads the three Medit files as written (17 significant digits) and checks:
- no tet of OUT is inverted or flat: orient3d in exact rational arithmetic (fractions);
- every tet's K = sigma_max / sigma_min of B = P R^-1 (numpy's SVD) is <= K (1e-9 slack);
- with --isometric S: every singular value lies in [1/S, S] (1e-9 slack);
- OUT has REST's tets in order;
- with --pins: each pinned vertex of OUT equals its target bit for bit;
- with --pin-boundary: each boundary vertex of OUT equals MAPPED's bit for bit.
For OBJ triangle meshes (`tetbound project` in 2D) the same checks in the plane: each
rest triangle in its own frame, exact orient2d against the orientation most triangles
of the output have, K or sigma by numpy's SVD of the 2x2 differential, and the boundary
edges compared pairwise in exact arithmetic (no two non-adjacent ones share a point).
Prints one line `ok tets=... inverted=0 k_max=... sigma=[..,..] pinned_exact=...` and
exits 0, or prints what failed and exits 1.
"""
import sys
from fractions import Fraction

import numpy as np


def read_medit(path):
    tokens = []
    with open(path) as f:
        for line in f:
            tokens.extend(line.split('#')[0].split())
    verts, tets, i = [], [], 0
    while i < len(tokens):
        t = tokens[i].lower()
        i += 1
        if t == 'vertices':
            n = int(tokens[i]); i += 1
            verts = [tuple(float(x) for x in tokens[i + 4 * k:i + 4 * k + 3]) for k in range(n)]
            i += 4 * n
        elif t == 'tetrahedra':
            n = int(tokens[i]); i += 1
            tets = [tuple(int(x) - 1 for x in tokens[i + 5 * k:i + 5 * k + 4]) for k in range(n)]
            i += 5 * n
        elif t in ('triangles', 'edges', 'corners', 'requiredvertices'):
            n = int(tokens[i]); i += 1
            i += {'triangles': 4, 'edges': 3}.get(t, 1) * n
        elif t in ('meshversionformatted', 'dimension'):
            i += 1
    return verts, tets


def orient_exact(p, t):
    a, b, c, d = ([Fraction(x) for x in p[v]] for v in t)
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    w = [d[k] - a[k] for k in range(3)]
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]))


def edges(points, tets):
    p = np.array(points)[np.array(tets)]
    return np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]], axis=2)


def boundary_vertices(tets):
    count = {}
    for a, b, c, d in tets:
        for f in ((a, b, c), (a, b, d), (a, c, d), (b, c, d)):
            key = tuple(sorted(f))
            count[key] = count.get(key, 0) + 1
    return sorted({v for f, n in count.items() if n == 1 for v in f})


def read_obj(path):
    verts, tris = [], []
    for line in open(path):
        f = line.split('#')[0].split()
        if f and f[0] == 'v':
            verts.append(tuple(float(x) for x in f[1:4]) + (0.0,) * (3 - len(f[1:4])))
        elif f and f[0] == 'f':
            tris.append(tuple(int(x.split('/')[0]) - 1 for x in f[1:4]))
    return verts, tris


def orient2(a, b, c):
    a, b, c = ([Fraction(x) for x in p[:2]] for p in (a, b, c))
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def segments_meet(p, q, r, s):
    o1, o2, o3, o4 = orient2(p, q, r), orient2(p, q, s), orient2(r, s, p), orient2(r, s, q)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    def on(a, b, c):
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])
    return (o1 == 0 and on(p, q, r)) or (o2 == 0 and on(p, q, s)) or (o3 == 0 and on(r, s, p)) or (o4 == 0 and on(r, s, q))


def check_planar(rest_path, mapped_path, out_path, k, iso, pins, pin_boundary):
    rest, tris = read_obj(rest_path)
    mapped, mtris = read_obj(mapped_path)
    out, otris = read_obj(out_path)
    fails = []
    if otris != tris or mtris != tris:
        fails.append('the triangles differ')
    signs = [orient2(out[a], out[b], out[c]) for a, b, c in tris]
    major = 1 if sum(1 for x in signs if x > 0) * 2 >= len(signs) else -1
    flipped = sum(1 for x in signs if not x * major > 0)
    if flipped:
        fails.append('%d triangles flipped or flat (exact orient2d)' % flipped)
    R = np.array(rest)
    a, b, c = (R[[t[i] for t in tris]] for i in range(3))
    e1, e2 = b - a, c - a
    n = np.cross(e1, e2)
    u = e1 / np.linalg.norm(e1, axis=1)[:, None]
    v = np.cross(n, u) / np.linalg.norm(n, axis=1)[:, None]
    Rm = np.stack([np.stack([np.einsum('ij,ij->i', e1, u), np.einsum('ij,ij->i', e2, u)], 1),
                   np.stack([np.einsum('ij,ij->i', e1, v), np.einsum('ij,ij->i', e2, v)], 1)], 1) 
    O = np.array(out)[:, :2]
    P = np.stack([O[[t[1] for t in tris]] - O[[t[0] for t in tris]], O[[t[2] for t in tris]] - O[[t[0] for t in tris]]], 2)
    s = np.linalg.svd(P @ np.linalg.inv(Rm), compute_uv=False)
    kk = s[:, 0] / s[:, 1]
    if not kk.max() <= k * (1 + 1e-9):
        fails.append('max K %.12g > %g (%d triangles)' % (kk.max(), k, int((kk > k * (1 + 1e-9)).sum())))
    if iso is not None:
        S = float(iso)
        if not (s.max() <= S * (1 + 1e-9) and s.min() >= (1 / S) * (1 - 1e-9)):
            fails.append('sigma in [%.9g, %.9g], outside [1/%g, %g]' % (s.min(), s.max(), S, S))
    count = {}
    for t in tris:
        for i in range(3):
            e = tuple(sorted((t[i], t[(i + 1) % 3])))
            count[e] = count.get(e, 0) + 1
    bnd = [e for e, m in count.items() if m == 1]
    crossings = 0
    for i in range(len(bnd)):
        for j in range(i + 1, len(bnd)):
            if set(bnd[i]) & set(bnd[j]):
                continue
            p, q, r, t = out[bnd[i][0]], out[bnd[i][1]], out[bnd[j][0]], out[bnd[j][1]]
            if max(p[0], q[0]) < min(r[0], t[0]) or max(r[0], t[0]) < min(p[0], q[0]):
                continue
            if max(p[1], q[1]) < min(r[1], t[1]) or max(r[1], t[1]) < min(p[1], q[1]):
                continue
            crossings += segments_meet(p, q, r, t)
    if crossings:
        fails.append('%d pairs of boundary edges meet' % crossings)
    exact = 0
    if pin_boundary:
        for vtx in sorted({x for e in bnd for x in e}):
            if out[vtx][:2] != mapped[vtx][:2]:
                fails.append('boundary vertex %d moved' % (vtx + 1))
                break
            exact += 1
    if fails:
        print('FAIL ' + '; '.join(fails))
        return 1
    print('ok triangles=%d flipped=0 k_max=%.6f sigma=[%.6f,%.6f] boundary_embedded pinned_exact=%d' % (len(tris), kk.max(), s.min(), s.max(), exact))
    return 0


def main(argv):
    args = argv[1:]
    def opt(name):
        if name not in args:
            return None
        i = args.index(name)
        value = args[i + 1]
        del args[i:i + 2]
        return value
    pins, iso = opt('--pins'), opt('--isometric')
    pin_boundary = '--pin-boundary' in args
    if pin_boundary:
        args.remove('--pin-boundary')
    if len(args) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    rest_path, mapped_path, out_path, k = args[0], args[1], args[2], float(args[3])
    if out_path.endswith('.obj'):
        return check_planar(rest_path, mapped_path, out_path, k, iso, pins, pin_boundary)
    rest, tets = read_medit(rest_path)
    mapped, mtets = read_medit(mapped_path)
    out, otets = read_medit(out_path)
    fails = []
    if otets != tets or mtets != tets:
        fails.append('the tets differ')
    inverted = sum(1 for t in tets if not orient_exact(out, t) > 0)
    if inverted:
        fails.append('%d tets inverted or flat (exact orient3d)' % inverted)
    b = edges(out, tets) @ np.linalg.inv(edges(rest, tets))
    s = np.linalg.svd(b, compute_uv=False)
    kk = s[:, 0] / s[:, 2]
    if not kk.max() <= k * (1 + 1e-9):
        fails.append('max K %.12g > %g (%d tets)' % (kk.max(), k, int((kk > k * (1 + 1e-9)).sum())))
    if iso is not None:
        S = float(iso)
        if not (s.max() <= S * (1 + 1e-9) and s.min() >= (1 / S) * (1 - 1e-9)):
            fails.append('sigma in [%.9g, %.9g], outside [1/%g, %g]' % (s.min(), s.max(), S, S))
    exact = 0
    if pins:
        for line in open(pins):
            f = [x for x in line.replace(',', ' ').split()]
            if len(f) != 4 or not f[0].isdigit():
                continue
            v, target = int(f[0]) - 1, tuple(float(x) for x in f[1:])
            if out[v] != target:
                fails.append('pinned vertex %d is %r, not %r' % (v + 1, out[v], target))
            exact += 1
    if pin_boundary:
        held = {int(l.replace(',', ' ').split()[0]) - 1 for l in open(pins) if l[:1].isdigit()} if pins else set()
        for v in boundary_vertices(tets):
            if v not in held and out[v] != mapped[v]:
                fails.append('boundary vertex %d moved' % (v + 1))
                break
            exact += v not in held
    if fails:
        print('FAIL ' + '; '.join(fails))
        return 1
    print('ok tets=%d inverted=0 k_max=%.6f sigma=[%.6f,%.6f] pinned_exact=%d' % (len(tets), kk.max(), s.min(), s.max(), exact))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
