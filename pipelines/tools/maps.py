#!/usr/bin/env python3
"""Write rest/mapped mesh pairs for `tetbound project` (no Rust, no third-party modules).

  maps.py table2 N OUT_PREFIX
      The paper's Table 2 (Section 5.5): a Kuhn grid of the unit cube with N cells per side
      (6 N^3 tets) and its image under f(x,y,z) = (x, y + x^2 sin(5 pi x), z + x^2 cos(5 pi x)).
      Writes OUT_PREFIX.rest.mesh and OUT_PREFIX.mapped.mesh.

  maps.py twist MESH OUT_PREFIX [--angle DEG] [--ends FRACTION] [--interior twist|rest]
      A twist about the mesh's longest bounding-box axis: the angle grows linearly from 0 at
      one end to DEG (default 90) at the other. The vertices within FRACTION (default 0.05)
      of the box length of either end are positional constraints (OUT_PREFIX.pins.csv, their
      twisted positions). The other vertices of OUT_PREFIX.mapped.mesh are twisted too
      (--interior twist, the default), or left where MESH has them (--interior rest: the
      projection must carry the twist from the pinned ends into the part; the tets between
      a rotated end and the rest are sheared or inverted). OUT_PREFIX.rest.mesh is MESH.

  maps.py tangle MESH OUT_PREFIX [--amplitude A] [--interior L]
      An untangling problem: the boundary vertices are moved by a smooth large deformation
      (a bend of the longest axis plus a bulge, A x the box diagonal, default 0.08) and each
      interior vertex by L (default 0.3) times the same displacement: the tets between the
      moved boundary and the lagging interior invert. Run `tetbound project REST MAPPED
      --pin-boundary` on the pair.

  maps.py flatten SURFACE.off OUT_PREFIX [--triangles N] [--seed V]
      A 2D problem (Section 5.4): a disk of N (default 2000) triangles grown breadth first
      around vertex V (default 0) of a closed triangle surface, mapped into the plane by the discrete
      harmonic map with cotangent weights, its boundary on the unit circle by arc length.
      Cotangent weights go negative at obtuse angles, so on a poor surface triangulation
      some triangles flip. Writes OUT_PREFIX.rest.obj (the patch in 3D) and
      OUT_PREFIX.mapped.obj (the planar map); needs numpy (python3-numpy) for the solve.

MESH is a Medit .mesh file (as CGAL Mesh_3 writes it; `tetbound convert x.1 x.mesh` turns
a TetGen mesh into one). Coordinates are written with 17 significant digits, so the pins
and the mapped boundary are read back bit for bit. The script prints the fraction of
inverted tets of each mapped mesh it writes.
"""
import math
import sys


def read_medit(path):
    """Vertices (x, y, z, ref) and tets (a, b, c, d, ref, 0-based) and triangles of a Medit file."""
    tokens = []
    with open(path) as f:
        for line in f:
            line = line.split('#')[0]
            tokens.extend(line.split())
    verts, tets, tris = [], [], []
    i = 0
    while i < len(tokens):
        t = tokens[i].lower()
        i += 1
        if t == 'vertices':
            n = int(tokens[i]); i += 1
            for _ in range(n):
                verts.append([float(tokens[i]), float(tokens[i + 1]), float(tokens[i + 2]), int(tokens[i + 3])])
                i += 4
        elif t == 'tetrahedra':
            n = int(tokens[i]); i += 1
            for _ in range(n):
                tets.append([int(tokens[i + k]) - 1 for k in range(4)] + [int(tokens[i + 4])])
                i += 5
        elif t == 'triangles':
            n = int(tokens[i]); i += 1
            for _ in range(n):
                tris.append([int(tokens[i + k]) - 1 for k in range(3)] + [int(tokens[i + 3])])
                i += 4
        elif t == 'edges':
            n = int(tokens[i]); i += 1 + 3 * n
        elif t in ('corners', 'requiredvertices'):
            n = int(tokens[i]); i += 1 + n
        elif t == 'meshversionformatted':
            i += 1
        elif t == 'dimension':
            i += 1
    return verts, tets, tris


def write_medit(path, points, verts, tets, tris):
    with open(path + '.tmp', 'w') as f:
        f.write('MeshVersionFormatted 1\nDimension 3\nVertices\n%d\n' % len(points))
        for p, v in zip(points, verts):
            f.write('%r %r %r %d\n' % (p[0], p[1], p[2], v[3]))
        if tris:
            f.write('Triangles\n%d\n' % len(tris))
            for t in tris:
                f.write('%d %d %d %d\n' % (t[0] + 1, t[1] + 1, t[2] + 1, t[3]))
        f.write('Tetrahedra\n%d\n' % len(tets))
        for t in tets:
            f.write('%d %d %d %d %d\n' % (t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1, t[4]))
        f.write('End\n')
    import os
    os.replace(path + '.tmp', path)


def det(p, t):
    a, b, c, d = (p[i] for i in t[:4])
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    w = [d[k] - a[k] for k in range(3)]
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]))


def inverted_fraction(points, tets):
    return sum(1 for t in tets if not det(points, t) > 0) / len(tets)


def boundary_vertices(tets):
    count = {}
    for t in tets:
        a, b, c, d = t[:4]
        for f in ((a, b, c), (a, b, d), (a, c, d), (b, c, d)):
            key = tuple(sorted(f))
            count[key] = count.get(key, 0) + 1
    on = set()
    for f, n in count.items():
        if n == 1:
            on.update(f)
    return on


def table2(n, prefix):
    idx = lambda i, j, k: (i * (n + 1) + j) * (n + 1) + k
    verts = [[i / n, j / n, k / n, 0] for i in range(n + 1) for j in range(n + 1) for k in range(n + 1)]
    tets = []
    # Kuhn: each cube into the 6 tets along its main diagonal (one per permutation of the axes)
    perms = [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]
    for i in range(n):
        for j in range(n):
            for k in range(n):
                for perm in perms:
                    c = [i, j, k]
                    chain = [idx(*c)]
                    for axis in perm:
                        c[axis] += 1
                        chain.append(idx(*c))
                    t = chain + [1]
                    if det(verts, t) < 0:
                        t[1], t[2] = t[2], t[1]
                    tets.append(t)
    mapped = []
    for x, y, z, _ in verts:
        a = 5 * math.pi * x
        mapped.append([x, y + x * x * math.sin(a), z + x * x * math.cos(a)])
    write_medit(prefix + '.rest.mesh', [v[:3] for v in verts], verts, tets, [])
    write_medit(prefix + '.mapped.mesh', mapped, verts, tets, [])
    print('%s: %d vertices, %d tets, %.2f%% inverted' % (prefix, len(verts), len(tets), 100 * inverted_fraction(mapped, tets)))


def box(verts):
    lo = [min(v[k] for v in verts) for k in range(3)]
    hi = [max(v[k] for v in verts) for k in range(3)]
    return lo, hi


def twist(mesh, prefix, angle, ends, interior):
    verts, tets, tris = read_medit(mesh)
    lo, hi = box(verts)
    axis = max(range(3), key=lambda k: hi[k] - lo[k])
    a1, a2 = [k for k in range(3) if k != axis]
    c1, c2 = (lo[a1] + hi[a1]) / 2, (lo[a2] + hi[a2]) / 2
    length = hi[axis] - lo[axis]
    mapped, pins = [], []
    for i, v in enumerate(verts):
        t = (v[axis] - lo[axis]) / length
        th = math.radians(angle) * t
        p = list(v[:3])
        x, y = v[a1] - c1, v[a2] - c2
        p[a1] = c1 + x * math.cos(th) - y * math.sin(th)
        p[a2] = c2 + x * math.sin(th) + y * math.cos(th)
        pinned = t <= ends or t >= 1 - ends
        mapped.append(p if pinned or interior == 'twist' else list(v[:3]))
        if pinned:
            pins.append((i + 1, p))
    write_medit(prefix + '.rest.mesh', [v[:3] for v in verts], verts, tets, tris)
    write_medit(prefix + '.mapped.mesh', mapped, verts, tets, tris)
    with open(prefix + '.pins.csv', 'w') as f:
        f.write('vertex,x,y,z\n')
        for i, p in pins:
            f.write('%d,%r,%r,%r\n' % (i, p[0], p[1], p[2]))
    print('%s: %d vertices, %d tets, %d pinned, %.2f%% inverted' % (prefix, len(verts), len(tets), len(pins), 100 * inverted_fraction(mapped, tets)))


def tangle(mesh, prefix, amplitude, interior):
    verts, tets, tris = read_medit(mesh)
    lo, hi = box(verts)
    diag = math.sqrt(sum((hi[k] - lo[k]) ** 2 for k in range(3)))
    axis = max(range(3), key=lambda k: hi[k] - lo[k])
    side = [k for k in range(3) if k != axis]
    length = hi[axis] - lo[axis]
    centre = [(lo[k] + hi[k]) / 2 for k in range(3)]
    on = boundary_vertices(tets)
    mapped = []
    for i, v in enumerate(verts):
        t = (v[axis] - lo[axis]) / length
        d = [0.0, 0.0, 0.0]
        # a bend: the long axis follows a parabola in the first side direction
        d[side[0]] += amplitude * diag * 4 * t * (1 - t)
        # a bulge: outward along the second side direction, strongest mid-length
        r = (v[side[1]] - centre[side[1]]) / (hi[side[1]] - lo[side[1]])
        d[side[1]] += amplitude * diag * r * math.sin(math.pi * t) * 2
        w = 1.0 if i in on else interior
        mapped.append([v[k] + w * d[k] for k in range(3)])
    write_medit(prefix + '.rest.mesh', [v[:3] for v in verts], verts, tets, tris)
    write_medit(prefix + '.mapped.mesh', mapped, verts, tets, tris)
    print('%s: %d vertices, %d tets, %d boundary vertices, %.2f%% inverted' % (prefix, len(verts), len(tets), len(on), 100 * inverted_fraction(mapped, tets)))


def read_off(path):
    tokens = []
    with open(path) as f:
        for line in f:
            tokens.extend(line.split('#')[0].split())
    i = 1 if tokens[0].upper() == 'OFF' else 0
    nv, nf = int(tokens[i]), int(tokens[i + 1])
    i += 3
    verts = []
    for _ in range(nv):
        verts.append([float(tokens[i]), float(tokens[i + 1]), float(tokens[i + 2])])
        i += 3
    tris = []
    for _ in range(nf):
        k = int(tokens[i])
        f = [int(x) for x in tokens[i + 1:i + 1 + k]]
        i += 1 + k
        for j in range(1, k - 1):  # fan-triangulate polygons
            tris.append([f[0], f[j], f[j + 1]])
    return verts, tris


def flatten(off, prefix, size, seed):
    import numpy as np
    verts, tris = read_off(off)
    by_vertex = {}
    for t, f in enumerate(tris):
        for v in f:
            by_vertex.setdefault(v, []).append(t)

    # grow a topological disk triangle by triangle, breadth first from a triangle of the
    # seed vertex: a triangle joins across a boundary edge when its third vertex is new
    # (one edge shared) or when it fills a notch (two boundary edges shared)
    edge_tris = {}
    for t, f in enumerate(tris):
        for k in range(3):
            edge_tris.setdefault(frozenset((f[k], f[(k + 1) % 3])), []).append(t)
    first = by_vertex[seed][0]
    inside, verts_in = {first}, set(tris[first])
    bnd = {frozenset((tris[first][k], tris[first][(k + 1) % 3])) for k in range(3)}
    queue = [first]
    head = 0
    while head < len(queue) and len(inside) < size:
        t0 = queue[head]
        head += 1
        f0 = tris[t0]
        for k in range(3):
            e = frozenset((f0[k], f0[(k + 1) % 3]))
            for t in edge_tris[e]:
                if t in inside or len(inside) >= size:
                    continue
                f = tris[t]
                es = [frozenset((f[m], f[(m + 1) % 3])) for m in range(3)]
                shared = [x for x in es if x in bnd]
                o = [v for v in f if v not in e][0]
                ok = (len(shared) == 1 and o not in verts_in) or (len(shared) == 2)
                if not ok:
                    continue
                inside.add(t)
                verts_in.update(f)
                for x in es:
                    if x in bnd:
                        bnd.remove(x)
                    else:
                        bnd.add(x)
                queue.append(t)
    ts = sorted(inside)
    vs = sorted(verts_in)
    directed = {}
    for t in ts:
        a, b, c = tris[t]
        for x, y in ((a, b), (b, c), (c, a)):
            if frozenset((x, y)) in bnd:
                directed[x] = y
    start = next(iter(directed))
    loop, v = [start], directed[start]
    while v != start:
        loop.append(v)
        v = directed[v]
    assert len(loop) == len(bnd), "the patch boundary is not one loop"
    r = len(ts)
    index = {v: i for i, v in enumerate(vs)}
    n = len(vs)
    pts = np.array([verts[v] for v in vs])
    # boundary on the unit circle by arc length
    lengths = [np.linalg.norm(pts[index[loop[(i + 1) % len(loop)]]] - pts[index[loop[i]]]) for i in range(len(loop))]
    total = sum(lengths)
    uv = np.zeros((n, 2))
    acc = 0.0
    for i, v in enumerate(loop):
        a = 2 * math.pi * acc / total
        uv[index[v]] = [math.cos(a), math.sin(a)]
        acc += lengths[i]
    on = np.zeros(n, bool)
    on[[index[v] for v in loop]] = True
    # cotangent Laplacian
    L = np.zeros((n, n))
    for t in ts:
        ids = [index[v] for v in tris[t]]
        for k in range(3):
            i, j, o = ids[k], ids[(k + 1) % 3], ids[(k + 2) % 3]
            u, w = pts[i] - pts[o], pts[j] - pts[o]
            cot = np.dot(u, w) / max(np.linalg.norm(np.cross(u, w)), 1e-300)
            L[i, j] -= cot / 2
            L[j, i] -= cot / 2
            L[i, i] += cot / 2
            L[j, j] += cot / 2
    free = ~on
    rhs = -L[np.ix_(free, on)] @ uv[on]
    uv[free] = np.linalg.solve(L[np.ix_(free, free)], rhs)
    local = [[index[v] for v in tris[t]] for t in ts]
    with open(prefix + '.rest.obj', 'w') as f:
        f.write('# %s: a disk of %d triangles around vertex %d\n' % (off, r, seed))
        for p in pts:
            f.write('v %r %r %r\n' % (float(p[0]), float(p[1]), float(p[2])))
        for t in local:
            f.write('f %d %d %d\n' % (t[0] + 1, t[1] + 1, t[2] + 1))
    with open(prefix + '.mapped.obj', 'w') as f:
        f.write('# cotangent harmonic map of %s.rest.obj, boundary on the unit circle\n' % prefix)
        for p in uv:
            f.write('v %r %r\n' % (float(p[0]), float(p[1])))
        for t in local:
            f.write('f %d %d %d\n' % (t[0] + 1, t[1] + 1, t[2] + 1))
    def area(t):
        a, b, c = (uv[i] for i in t)
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    signs = [area(t) for t in local]
    major = 1 if sum(1 for a in signs if a > 0) >= len(signs) / 2 else -1
    flipped = sum(1 for a in signs if not a * major > 0)
    print('%s: %d triangles asked, %d vertices, %d triangles, %d boundary vertices, %d flipped (%.2f%%)' % (prefix, size, n, len(ts), len(loop), flipped, 100.0 * flipped / len(ts)))


def option(args, name, default):
    if name in args:
        i = args.index(name)
        value = float(args[i + 1])
        del args[i:i + 2]
        return value
    return default


def main(argv):
    if len(argv) < 2 or argv[1] in ('-h', '--help'):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    args = argv[2:]
    cmd = argv[1]
    if cmd == 'table2' and len(args) == 2:
        table2(int(args[0]), args[1])
    elif cmd == 'twist':
        angle, ends = option(args, '--angle', 90.0), option(args, '--ends', 0.05)
        interior = 'twist'
        if '--interior' in args:
            i = args.index('--interior')
            interior = args[i + 1]
            del args[i:i + 2]
        if len(args) != 2 or interior not in ('twist', 'rest'):
            print(__doc__, file=sys.stderr); return 2
        twist(args[0], args[1], angle, ends, interior)
    elif cmd == 'tangle':
        amplitude, interior = option(args, '--amplitude', 0.08), option(args, '--interior', 0.3)
        if len(args) != 2:
            print(__doc__, file=sys.stderr); return 2
        tangle(args[0], args[1], amplitude, interior)
    elif cmd == 'flatten':
        size, seed = option(args, '--triangles', 2000), option(args, '--seed', 0)
        if len(args) != 2:
            print(__doc__, file=sys.stderr); return 2
        flatten(args[0], args[1], int(size), int(seed))
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
