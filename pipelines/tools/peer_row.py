#!/usr/bin/env python3
"""Run one peer optimiser (TetGen -r...O, or a gmsh optimiser) on one mesh and
always leave exactly one Table-1 row, in the column schema of improve_row.py.

Usage:
  peer_row.py --row ROW.csv --case CASE --generator GEN --cmd-file MESH.cmd --mesh MESH
              --peer NAME --kind tetgen|gmsh --args ARGS --work DIR --log LOG
              --tetbound TETBOUND [--timeout SECONDS] [--nice "nice -n 10"] [--mem-mb MB]

  --kind tetgen --args "-rqS0O9/7"      runs `tetgen -rqS0O9/7 in` on in.node/.ele/.face
  --kind gmsh   --args "Netgen 1"       calls gmsh.model.mesh.optimize("Netgen", force=True,
                                        niter=1) of the installed libgmsh (Debian package
                                        gmsh) through ctypes; method "" is gmsh's default.

What is measured, not assumed (by `tetbound compare IN OUT` and `tetbound quality`):
  keeps_connectivity  yes iff the output has the same vertices (same count) and the same
                      set of tets (as vertex sets) as the peer's input;
  status              done (output differs from the input), unchanged (same tets and every
                      vertex within 1e-12 of the bounding-box diagonal), error (with reason);
  k_*, dihedral_*, inverted_*  from `tetbound quality` on the peer's input and output files;
  vertices, tets      the input's; vertices_after, tets_after the output's;
  boundary_displacement  largest move of an input boundary vertex / bbox diagonal (vertices
                      are matched by file position: TetGen keeps the input points first, and
                      gmsh keeps the tags, which classify_msh makes 1..n in file order);
  volume_change       relative change of the summed signed tet volume;
  seconds             wall time of the peer process (reading, optimising and writing).
The row is written to a temporary file and renamed into place. Exit status is 0 whenever a
row was written, so `make` carries on and a failure is a visible row.

Internal: peer_row.py --gmsh-run IN.msh OUT.msh METHOD NITER  (the gmsh child process).
"""
import argparse
import csv
import ctypes
import ctypes.util
import glob
import os
import shlex
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from improve_row import COLS as BASE_COLS  # noqa: E402
import improve_row  # noqa: E402

COLS = BASE_COLS + ["vertices_after", "tets_after"]


def write_row(path, row):
    improve_row.write_row(path, row, COLS)


def _lines(path):
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if line:
                yield line


# ---- gmsh's .msh, rewritten for its optimisers ----------------------------------------
def parse_msh(path):
    """Gmsh .msh 4.1 ASCII -> dict(entities=[lines], nodes=[(dim, tag, [(id, xyz)])],
    elements=[(dim, tag, type, [(id, [nodes])])])."""
    with open(path) as f:
        lines = f.read().split("\n")
    i, out = 0, {"entities": None, "nodes": [], "elements": []}
    while i < len(lines):
        s = lines[i].strip()
        if s == "$MeshFormat":
            if not lines[i + 1].split()[0].startswith("4"):
                raise ValueError(f"{path}: only .msh 4.x is read here")
        elif s == "$Entities":
            j = lines.index("$EndEntities", i)
            out["entities"] = lines[i + 1:j]
            i = j
        elif s == "$Nodes":
            nb = int(lines[i + 1].split()[0])
            i += 2
            for _ in range(nb):
                d, tag, par, n = (int(x) for x in lines[i].split())
                ids = [int(lines[i + 1 + k]) for k in range(n)]
                xyz = [tuple(float(x) for x in lines[i + 1 + n + k].split()[:3]) for k in range(n)]
                out["nodes"].append((d, tag, list(zip(ids, xyz))))
                i += 1 + 2 * n
            continue
        elif s == "$Elements":
            nb = int(lines[i + 1].split()[0])
            i += 2
            for _ in range(nb):
                d, tag, typ, n = (int(x) for x in lines[i].split())
                els = []
                for k in range(n):
                    t = [int(x) for x in lines[i + 1 + k].split()]
                    els.append((t[0], t[1:]))
                out["elements"].append((d, tag, typ, els))
                i += 1 + n
            continue
        i += 1
    return out


def classify_msh(src, dst):
    """Rewrite tetbound's .msh (every node on the volume entity) the way gmsh itself would
    write a mesh: nodes of boundary triangles on their surface entity, only interior nodes on
    the volume, and each volume bounded by the surfaces. Without this gmsh's optimisers treat
    boundary nodes as free interior nodes (Relocate3D then moves the boundary and inverts tets)."""
    m = parse_msh(src)
    if not m["entities"]:
        raise ValueError(f"{src}: no $Entities")
    on_surf = {}
    for d, tag, typ, els in m["elements"]:
        if d == 2:
            for _, v in els:
                for n in v:
                    on_surf.setdefault(n, tag)
    coords = {}
    order = []
    vol_of = {}
    for d, tag, blk in m["nodes"]:
        for nid, xyz in blk:
            coords[nid] = xyz
            order.append(nid)
            vol_of[nid] = (d, tag)
    blocks = {}
    for nid in order:
        key = (2, on_surf[nid]) if nid in on_surf else vol_of[nid]
        blocks.setdefault(key, []).append(nid)
    # entities: keep points/curves/surfaces, list all surfaces as the boundary of each volume
    ent = [l for l in m["entities"] if l.strip()]
    np_, nc, ns, nv = (int(x) for x in ent[0].split())
    surf_tags = [int(l.split()[0]) for l in ent[1 + np_ + nc:1 + np_ + nc + ns]]
    new_ent = ent[:1 + np_ + nc + ns]
    for l in ent[1 + np_ + nc + ns:1 + np_ + nc + ns + nv]:
        t = l.split()
        nphys = int(t[7])
        head = t[:8 + nphys]
        new_ent.append(" ".join(head + [str(len(surf_tags))] + [str(s) for s in surf_tags]))
    out = ["$MeshFormat", "4.1 0 8", "$EndMeshFormat", "$Entities"] + new_ent + ["$EndEntities"]
    # Node tags are renumbered 1..n block by block (surfaces, then volumes): gmsh renumbers
    # nodes in this order when it saves, so only then do input and output tags name the same
    # vertex (measured: with tetbound's order a CGAL mesh came back with permuted tags).
    keys = sorted(blocks)
    new = {}
    for k in keys:
        for nid in blocks[k]:
            new[nid] = len(new) + 1
    out += ["$Nodes", f"{len(keys)} {len(new)} 1 {len(new)}"]
    for d, tag in keys:
        b = blocks[(d, tag)]
        out.append(f"{d} {tag} 0 {len(b)}")
        out += [str(new[n]) for n in b]
        out += ["%.17g %.17g %.17g" % coords[n] for n in b]
    out.append("$EndNodes")
    ne = sum(len(e[3]) for e in m["elements"])
    alle = [x for e in m["elements"] for x, _ in e[3]]
    out += ["$Elements", f"{len(m['elements'])} {ne} {min(alle)} {max(alle)}"]
    for d, tag, typ, els in m["elements"]:
        out.append(f"{d} {tag} {typ} {len(els)}")
        out += [" ".join(str(x) for x in [eid] + [new[n] for n in v]) for eid, v in els]
    out.append("$EndElements")
    tmp = f"{dst}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, dst)
    return len(on_surf), len(new) - len(on_surf)


def dedupe_faces(path):
    """CGAL's .mesh lists every boundary triangle twice (once per side); TetGen warns
    "Ignore a duplicated subface" for each. Keep the first of each vertex set."""
    if not os.path.exists(path):
        return 0
    rows = list(_lines(path))
    n = int(rows[0][0])
    seen, keep = set(), []
    for t in rows[1:1 + n]:
        k = frozenset(t[1:4])
        if k not in seen:
            seen.add(k)
            keep.append(t)
    if len(keep) < n:
        with open(path, "w") as f:
            f.write(f"{len(keep)} {rows[0][1] if len(rows[0]) > 1 else 0}\n")
            for i, t in enumerate(keep):
                f.write(" ".join([str(i + int(rows[1][0]))] + t[1:]) + "\n")
    return n - len(keep)


# ---- tetbound quality and compare -----------------------------------------------------
def tetbound_row(tetbound, *args):
    """The last CSV row that `tetbound ARGS...` prints."""
    r = subprocess.run([tetbound, *args], capture_output=True, text=True)
    what = " ".join(["tetbound", *args])
    if r.returncode != 0:
        raise RuntimeError(f"{what}: exit {r.returncode}: "
                           f"{(r.stderr.strip().splitlines() or [''])[-1]}")
    rows = list(csv.DictReader(r.stdout.splitlines()))
    if not rows:
        raise RuntimeError(f"{what}: no row")
    return rows[-1]


def quality(tetbound, path):
    return tetbound_row(tetbound, "quality", path)


# ---- the gmsh child: libgmsh through ctypes (the Python API is the same C calls) --------
def find_libgmsh():
    for name in [ctypes.util.find_library("gmsh")] + sorted(
            glob.glob("/usr/lib/*/libgmsh.so*") + glob.glob("/usr/lib/libgmsh.so*"),
            reverse=True):
        if name:
            try:
                return ctypes.CDLL(name), name
            except OSError:
                pass
    return None, None


def gmsh_run(inp, outp, method, niter):
    lib, name = find_libgmsh()
    if lib is None:
        print("error: libgmsh not found. Install it: sudo apt-get install -y gmsh", file=sys.stderr)
        return 4
    ierr = ctypes.c_int()

    def chk(what):
        if ierr.value != 0:
            raise RuntimeError(f"{what} failed (ierr {ierr.value})")

    argv = (ctypes.c_char_p * 1)(b"gmsh")
    lib.gmshInitialize(1, argv, ctypes.c_int(0), ctypes.byref(ierr)); chk("initialize")
    lib.gmshOptionSetNumber(b"General.Terminal", ctypes.c_double(1), ctypes.byref(ierr))
    lib.gmshOptionSetNumber(b"General.Verbosity", ctypes.c_double(99), ctypes.byref(ierr))
    print(f"# libgmsh: {name}", flush=True)
    lib.gmshOpen(inp.encode(), ctypes.byref(ierr)); chk("open")
    t0 = time.monotonic()
    lib.gmshModelMeshOptimize(method.encode(), ctypes.c_int(1), ctypes.c_int(niter),
                              None, ctypes.c_size_t(0), ctypes.byref(ierr)); chk("optimize")
    print(f"# optimize({method!r}, force=1, niter={niter}): {time.monotonic() - t0:.3f} s",
          flush=True)
    lib.gmshOptionSetNumber(b"Mesh.MshFileVersion", ctypes.c_double(4.1), ctypes.byref(ierr))
    lib.gmshOptionSetNumber(b"Mesh.Binary", ctypes.c_double(0), ctypes.byref(ierr))
    tmp = outp[:-4] + ".part.msh"
    lib.gmshWrite(tmp.encode(), ctypes.byref(ierr)); chk("write")
    os.replace(tmp, outp)
    lib.gmshFinalize(ctypes.byref(ierr))
    return 0


def limit_memory(mb):
    if mb <= 0:
        return None

    def f():
        import resource
        lim = int(mb * 1024 * 1024)
        resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
    return f


# ---- one peer run --------------------------------------------------------------------
def run_peer(a, row):
    work = a.work
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    tb = a.tetbound
    nice = shlex.split(a.nice)
    if a.kind == "tetgen":
        if not shutil.which("tetgen"):
            raise RuntimeError("tetgen not found. Install it: sudo apt-get install -y tetgen")
        inp = os.path.join(work, "in.node")
        if a.mesh.endswith(".node"):
            for ext in ("node", "ele", "face"):
                src = a.mesh[:-5] + "." + ext
                if os.path.exists(src):
                    shutil.copyfile(src, os.path.join(work, "in." + ext))
        else:
            subprocess.run([tb, "convert", a.mesh, inp], check=True, capture_output=True)
        dedupe_faces(os.path.join(work, "in.face"))
        cmd = nice + ["tetgen"] + shlex.split(a.args) + ["in"]
        outp = os.path.join(work, "in.1.node")
        row["tool"] = f"{a.peer}: tetgen {a.args} IN"
        cwd = work
    else:
        if shutil.which("gmsh") is None and find_libgmsh()[0] is None:
            raise RuntimeError("gmsh not found. Install it: sudo apt-get install -y gmsh")
        raw = os.path.join(work, "raw.msh")
        subprocess.run([tb, "convert", a.mesh, raw], check=True, capture_output=True)
        inp = os.path.join(work, "in.msh")
        classify_msh(raw, inp)
        os.remove(raw)
        t = a.args.split()
        method = "" if not t or t[0] in ("default", "Gmsh", '""') else t[0]
        niter = int(t[1]) if len(t) > 1 else 1
        outp = os.path.join(work, "out.msh")
        cmd = nice + [sys.executable, os.path.abspath(__file__), "--gmsh-run",
                      os.path.abspath(inp), os.path.abspath(outp), method, str(niter)]
        row["tool"] = (f"{a.peer}: gmsh.model.mesh.optimize('{method}', force=True, "
                       f"niter={niter}) (libgmsh 4.8, defaults incl. Mesh.OptimizeThreshold=0.3)")
        cwd = work
    before = quality(tb, inp)
    logtmp = f"{a.log}.tmp.{os.getpid()}"
    t0 = time.monotonic()
    with open(logtmp, "w") as log:
        log.write("# (cd " + cwd + " && " + " ".join(shlex.quote(x) for x in cmd) + ")\n")
        log.flush()
        try:
            rc = subprocess.run(cmd, cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                timeout=a.timeout if a.timeout > 0 else None,
                                preexec_fn=limit_memory(a.mem_mb)).returncode
        except subprocess.TimeoutExpired:
            rc = "timeout"
    secs = time.monotonic() - t0
    os.replace(logtmp, a.log)
    row["exit_code"] = rc
    row["seconds"] = f"{secs:.3f}"
    row["vertices"], row["tets"] = before["vertices"], before["tets"]
    row["k_before"] = before["k_max"]
    row["dihedral_min_before"], row["dihedral_max_before"] = before["dihedral_min"], before["dihedral_max"]
    row["inverted_before"] = before["inverted"]
    if rc == "timeout":
        row["status"], row["reason"] = "timeout", f"killed after {a.timeout:g} s"
        return
    if rc != 0 or not os.path.exists(outp):
        last, err = "", ""
        with open(a.log) as f:
            for line in f:
                if line.strip():
                    last = line.strip()
                if line.startswith("Error"):  # gmsh's own message, e.g. Netgen not compiled in
                    err = line.strip()
        last = err or last
        mem = (f" (killed by signal {-rc}; address space limited to {a.mem_mb:g} MB, so it may "
               f"have run out)" if a.mem_mb > 0 and isinstance(rc, int) and rc < 0 else "")
        row["status"], row["reason"] = "error", f"exit {rc}{mem}: {last}"
        return
    after = quality(tb, outp)
    row["k_after"] = after["k_max"]
    row["dihedral_min_after"], row["dihedral_max_after"] = after["dihedral_min"], after["dihedral_max"]
    row["inverted_after"] = after["inverted"]
    row["vertices_after"], row["tets_after"] = after["vertices"], after["tets"]
    c = tetbound_row(tb, "compare", inp, outp)
    keeps = c["keeps_connectivity"] == "true"
    moved = int(c["vertices_moved"])
    displacement = float(c["boundary_displacement"])
    row["keeps_connectivity"] = "yes" if keeps else "no"
    row["boundary_displacement"] = f"{displacement:.6g}"
    row["volume_change"] = f"{float(c['volume_change']):.6g}"
    row["boundary"] = "fixed" if displacement == 0 else "moved"
    row["status"] = "unchanged" if keeps and moved == 0 else "done"
    row["reason"] = (f"moved {moved}/{c['vertices']} vertices; tets -{c['tets_removed']} "
                     f"+{c['tets_added']}; vertices -{c['vertices_removed']} +{c['vertices_added']}")


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--gmsh-run":
        _, _, inp, outp, method, niter = sys.argv
        return gmsh_run(inp, outp, method, int(niter))
    ap = argparse.ArgumentParser()
    for x in ("row", "case", "generator", "cmd-file", "mesh", "peer", "args", "work", "log",
              "tetbound"):
        ap.add_argument("--" + x, required=True)
    ap.add_argument("--kind", required=True, choices=["tetgen", "gmsh"])
    ap.add_argument("--timeout", type=float, default=0)
    ap.add_argument("--nice", default="")
    ap.add_argument("--mem-mb", type=float, default=4096,
                    help="address-space limit of the peer process (0 = none); tetgen -rq can "
                         "refine without end and was OOM-killed at 23 GB on a CGAL femur")
    a = ap.parse_args()
    gen_cmd = (open(a.cmd_file).read().strip().splitlines() or [""])[0] \
        if os.path.exists(a.cmd_file) else ""
    row = {"case": a.case, "generator": a.generator, "generator_cmd": gen_cmd,
           "tool": f"{a.peer}: {a.kind} {a.args}", "keeps_connectivity": "", "mesh": a.mesh}
    if not os.path.exists(a.mesh):
        txt = open(a.cmd_file).read().strip().splitlines() if os.path.exists(a.cmd_file) else []
        fail = [l for l in txt if l.startswith("FAILED")]
        row.update(status="generator_failed", reason=fail[0] if fail else "no mesh produced")
    else:
        try:
            run_peer(a, row)
        except subprocess.CalledProcessError as e:
            err = (e.stderr or b"").decode(errors="replace").strip().splitlines()
            row.update(status="error", reason=f"{' '.join(e.cmd[:2])}: exit {e.returncode}: "
                                              f"{err[-1] if err else ''}")
        except Exception as e:  # noqa: BLE001 -- every failure must become a row
            row.update(status="error", reason=f"{type(e).__name__}: {e}")
    write_row(a.row, row)
    print(f"{a.case} {a.peer}: {row['status']} {row.get('reason', '')}".rstrip())
    return 0


if __name__ == "__main__":
    sys.exit(main())
