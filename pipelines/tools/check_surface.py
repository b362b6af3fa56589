#!/usr/bin/env python3
"""Check that an OFF triangle surface is closed, manifold and consistently
oriented before it is meshed. Pure Python (no numpy).

Usage: check_surface.py FILE.off
Prints one line `FILE: ok V vertices, F triangles, C components, genus-ish chi`
and exits 0, or prints every problem and exits 1:
  - non-triangle faces, out-of-range or repeated vertex indices
  - an edge with other than exactly two incident triangles (open or non-manifold)
  - an edge used twice in the same direction (inconsistent orientation)
  - a non-manifold vertex (its incident triangles form more than one fan)
  - unreferenced vertices (reported as a warning only)
"""
import sys
from collections import defaultdict


def read_off(path):
    toks = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0]
            toks.extend(line.split())
    if not toks or not toks[0].endswith("OFF"):
        raise ValueError("not an OFF file (no OFF header)")
    i = 1 if toks[0] == "OFF" else 1
    nv, nf = int(toks[i]), int(toks[i + 1])
    i += 3
    verts = [tuple(map(float, toks[i + 3 * k:i + 3 * k + 3])) for k in range(nv)]
    i += 3 * nv
    faces = []
    for _ in range(nf):
        n = int(toks[i])
        faces.append(tuple(int(t) for t in toks[i + 1:i + 1 + n]))
        i += 1 + n
    return verts, faces


def main(path):
    problems, warnings = [], []
    verts, faces = read_off(path)
    nv = len(verts)
    directed = defaultdict(int)
    undirected = defaultdict(list)
    vfaces = defaultdict(list)
    for fi, f in enumerate(faces):
        if len(f) != 3:
            problems.append(f"face {fi} has {len(f)} vertices (not a triangle)")
            continue
        if len(set(f)) != 3 or not all(0 <= v < nv for v in f):
            problems.append(f"face {fi} {f}: repeated or out-of-range vertex index")
            continue
        for k in range(3):
            a, b = f[k], f[(k + 1) % 3]
            directed[(a, b)] += 1
            undirected[(min(a, b), max(a, b))].append(fi)
            vfaces[f[k]].append(fi)
    for e, fs in undirected.items():
        if len(fs) != 2:
            problems.append(f"edge {e}: {len(fs)} incident triangles ({'open' if len(fs) == 1 else 'non-manifold'})")
    for e, n in directed.items():
        if n > 1:
            problems.append(f"directed edge {e} used {n} times (inconsistent orientation)")
    # vertex manifoldness: the triangles around v must form one fan
    for v, fs in vfaces.items():
        adj = defaultdict(list)  # link edges: other two vertices of each face
        for fi in fs:
            o = [u for u in faces[fi] if u != v]
            adj[o[0]].append(o[1])
            adj[o[1]].append(o[0])
        start = next(iter(adj))
        seen, stack = {start}, [start]
        while stack:
            u = stack.pop()
            for w in adj[u]:
                if w not in seen:
                    seen.add(w)
                    stack.append(w)
        if len(seen) != len(adj):
            problems.append(f"vertex {v}: non-manifold (its triangles form more than one fan)")
    unused = nv - len(vfaces)
    if unused:
        warnings.append(f"{unused} unreferenced vertices")
    # connected components of the surface
    parent = list(range(len(faces)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    for fs in undirected.values():
        for g in fs[1:]:
            parent[find(fs[0])] = find(g)
    comps = len({find(i) for i in range(len(faces))}) if faces else 0
    chi = len(vfaces) - len(undirected) + len(faces)
    for w in warnings:
        print(f"{path}: warning: {w}")
    if problems:
        for p in problems[:20]:
            print(f"{path}: error: {p}", file=sys.stderr)
        if len(problems) > 20:
            print(f"{path}: error: ... and {len(problems) - 20} more", file=sys.stderr)
        print(f"{path}: NOT closed/manifold ({len(problems)} problems)", file=sys.stderr)
        return 1
    print(f"{path}: ok: {nv} vertices, {len(faces)} triangles, {comps} component(s), "
          f"Euler characteristic {chi}, closed, manifold, consistently oriented")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    try:
        sys.exit(main(sys.argv[1]))
    except (ValueError, IndexError) as e:
        print(f"{sys.argv[1]}: error: {e}", file=sys.stderr)
        sys.exit(1)
