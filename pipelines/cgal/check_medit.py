#!/usr/bin/env python3
"""Independent sanity check of a Medit .mesh file as written by CGAL Mesh_3.

Pure Python (no numpy). Usage: check_medit.py FILE.mesh [FILE.mesh ...]

Reports: section keywords in order, counts, significant digits of the vertex
coordinates, the orientation of every tetrahedron (exact sign of
det[b-a, c-a, d-a] for rows `a b c d ref`, computed with Fractions), the
ranges of the vertex/triangle/tetrahedron references, unreferenced vertices,
and how the Triangles section relates to the boundary of the tetrahedra
(each boundary face once or twice, and with which orientation).
Exit status 1 if a structural check fails.
"""

import sys
from collections import Counter
from fractions import Fraction

KEYWORDS = {
    "MeshVersionFormatted", "Dimension", "Vertices", "Edges", "Triangles",
    "Quadrilaterals", "Tetrahedra", "Hexahedra", "Corners", "RequiredVertices",
    "Ridges", "RequiredEdges", "Normals", "Tangents", "End",
}


def sig_digits(tok):
    """Significant digits in a decimal/scientific literal (trailing zeros kept
    only if written)."""
    t = tok.lstrip("+-")
    mant = t.split("e")[0].split("E")[0]
    digits = mant.replace(".", "").lstrip("0")
    return max(len(digits), 1)


def orient_sign(a, b, c, d):
    ax, ay, az = a
    u = (b[0] - ax, b[1] - ay, b[2] - az)
    v = (c[0] - ax, c[1] - ay, c[2] - az)
    w = (d[0] - ax, d[1] - ay, d[2] - az)
    det = (u[0] * (v[1] * w[2] - v[2] * w[1])
           - u[1] * (v[0] * w[2] - v[2] * w[0])
           + u[2] * (v[0] * w[1] - v[1] * w[0]))
    return (det > 0) - (det < 0), det


def check(path):
    ok = True
    with open(path) as f:
        lines = f.read().split("\n")
    print(f"== {path}")
    print(f"  first line: {lines[0]!r}; last non-empty line: "
          f"{next(l for l in reversed(lines) if l.strip())!r}")
    toks = []
    for ln, line in enumerate(lines, 1):
        for t in line.split():
            toks.append((t, ln))
    i = 0
    sections = []
    verts, vref, vdigits = [], [], Counter()
    tris, tets = [], []
    dim = None
    while i < len(toks):
        kw, ln = toks[i]
        i += 1
        if kw not in KEYWORDS:
            print(f"  !! unexpected token {kw!r} at line {ln}")
            return False
        sections.append((kw, ln))
        if kw == "End":
            break
        if kw in ("MeshVersionFormatted", "Dimension"):
            val = toks[i][0]
            i += 1
            if kw == "Dimension":
                dim = int(val)
            else:
                version = val
            continue
        n = int(toks[i][0])
        i += 1
        width = {"Vertices": dim + 1, "Edges": 3, "Triangles": 4,
                 "Quadrilaterals": 5, "Tetrahedra": 5, "Hexahedra": 9,
                 "Corners": 1, "RequiredVertices": 1, "Ridges": 1,
                 "RequiredEdges": 1}[kw]
        rows = [[t for t, _ in toks[i + k * width:i + (k + 1) * width]] for k in range(n)]
        i += n * width
        sections[-1] = (kw, ln, n)
        if kw == "Vertices":
            for r in rows:
                for t in r[:dim]:
                    vdigits[sig_digits(t)] += 1
                verts.append(tuple(Fraction(float(t)) for t in r[:dim]))
                vref.append(int(r[dim]))
        elif kw == "Triangles":
            tris = [tuple(int(x) for x in r) for r in rows]
        elif kw == "Tetrahedra":
            tets = [tuple(int(x) for x in r) for r in rows]
    trailing = [t for t, _ in toks[i:]]
    print(f"  MeshVersionFormatted {version}, Dimension {dim}")
    print("  sections: " + ", ".join(
        f"{s[0]}(line {s[1]}" + (f", n={s[2]})" if len(s) > 2 else ")") for s in sections))
    if trailing:
        print(f"  !! {len(trailing)} tokens after End")
        ok = False
    if version != "1" or dim != 3:
        print("  !! expected MeshVersionFormatted 1 / Dimension 3")
        ok = False
    nv = len(verts)
    print(f"  vertex coordinate significant digits: "
          + ", ".join(f"{k}:{v}" for k, v in sorted(vdigits.items())))
    print(f"  vertex refs: min {min(vref)} max {max(vref)}, histogram "
          f"{dict(sorted(Counter(vref).items()))}")

    # Tetrahedra
    signs = Counter()
    vol = Fraction(0)
    used = set()
    for t in tets:
        a, b, c, d, ref = t
        for v in t[:4]:
            if not 1 <= v <= nv:
                print(f"  !! vertex index {v} out of range in tet {t}")
                return False
        used.update(t[:4])
        s, det = orient_sign(verts[a - 1], verts[b - 1], verts[c - 1], verts[d - 1])
        signs[s] += 1
        vol += det / 6
    tref = Counter(t[4] for t in tets)
    print(f"  tetrahedra: {len(tets)}; orientation det[b-a,c-a,d-a]: "
          f"positive {signs[1]}, negative {signs[-1]}, zero {signs[0]}; "
          f"total signed volume {float(vol):.6g}")
    print(f"  tet refs: min {min(tref)} max {max(tref)}, histogram {dict(sorted(tref.items()))}")
    unused = nv - len(used)
    print(f"  vertices not used by any tet: {unused}")

    # Boundary of the tet mesh: faces used by exactly one tet, outward
    # orientation (for a positive tet a,b,c,d the outward faces are
    # (b,c,d), (a,d,c), (a,b,d), (a,c,b)).
    face_count = Counter()
    outward = {}
    for a, b, c, d, ref in tets:
        for f in ((b, c, d), (a, d, c), (a, b, d), (a, c, b)):
            k = frozenset(f)
            face_count[k] += 1
            outward[k] = f
    bnd = {k for k, c in face_count.items() if c == 1}
    nonmanifold = sum(1 for c in face_count.values() if c > 2)
    print(f"  boundary faces of the tets: {len(bnd)}; faces shared by >2 tets: {nonmanifold}")

    def same_cyclic(f, g):
        rots = {(g[0], g[1], g[2]), (g[1], g[2], g[0]), (g[2], g[0], g[1])}
        return tuple(f) in rots

    if tris:
        trefs = Counter(t[3] for t in tris)
        print(f"  triangles: {len(tris)}; refs min {min(trefs)} max {max(trefs)}, "
              f"histogram {dict(sorted(trefs.items()))}")
        mult = Counter(frozenset(t[:3]) for t in tris)
        print(f"  distinct triangles {len(mult)}; multiplicity histogram "
              f"{dict(sorted(Counter(mult.values()).items()))}")
        on_bnd = sum(1 for k in mult if k in bnd)
        print(f"  distinct triangles on the tet boundary: {on_bnd} of {len(mult)}; "
              f"tet boundary faces missing from Triangles: {len(bnd - set(mult))}")
        o = Counter()
        for t in tris:
            k = frozenset(t[:3])
            if k in bnd:
                o["outward" if same_cyclic(t[:3], outward[k]) else "inward"] += 1
            else:
                o["interior"] += 1
        print(f"  triangle orientation w.r.t. the adjacent tet: {dict(o)}")
    return ok


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    ok = all([check(p) for p in sys.argv[1:]])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
