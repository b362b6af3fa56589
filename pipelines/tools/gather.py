#!/usr/bin/env python3
"""Gather per-run rows into table1.csv and table1.md.

Usage: gather.py OUT_DIR HEADER_TEXT ROW.csv [ROW.csv ...]
Every ROW.csv named must exist (make guarantees it); rows are sorted by case, tetbound's
rows first, then the peers' (rows whose tool does not start with "tetbound", see peers.mk).
Peer rows may carry vertices_after / tets_after; the markdown shows "before→after" there.
Both outputs are written to temporary names and renamed into place.
"""
import csv
import os
import shutil
import sys


def f(x, fmt):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return x or ""
    if v == float("inf"):
        return "inf"
    return fmt.format(v)


def is_peer(r):
    return not r.get("tool", "tetbound").startswith("tetbound")


def before_after(r, col):
    b, a = r.get(col, ""), r.get(col + "_after", "")
    return f"{b}→{a}" if a and a != b else b


def main():
    out, header, paths = sys.argv[1], sys.argv[2], sys.argv[3:]
    rows, cols = [], []
    for p in paths:
        with open(p, newline="") as fh:
            r = list(csv.DictReader(fh))
        if not r:
            r = [{"case": os.path.basename(p), "status": "error", "reason": "empty row file"}]
        for x in r:
            for c in x:
                if c not in cols:
                    cols.append(c)
        rows.extend(r)
    rows.sort(key=lambda r: (r.get("case", ""), is_peer(r), r.get("tool", "")))
    os.makedirs(out, exist_ok=True)
    # each tetbound row's pictures (improve --plot and --render, beside the rows folder),
    # copied next to the table so that its links work where the table is
    plots = {}
    for p in paths:
        case = os.path.basename(p)[:-4]
        links = []
        for name, label in ((case + ".svg", "K, angles"), (case + "-mesh.png", "mesh")):
            src = os.path.join(os.path.dirname(os.path.dirname(p)), "plots", name)
            if os.path.exists(src):
                os.makedirs(os.path.join(out, "plots"), exist_ok=True)
                shutil.copyfile(src, os.path.join(out, "plots", name))
                links.append(f"[{label}](plots/{name})")
        if links:
            plots[case] = " · ".join(links)
    tmp = os.path.join(out, f".table1.csv.{os.getpid()}")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({c: r.get(c, "") for c in cols})
    os.replace(tmp, os.path.join(out, "table1.csv"))

    md = [header.replace("\\n", "\n"), "",
          "| mesh | generator | tool | keeps conn. | vertices | tets | K before | K after | "
          "dihedral before (deg) | dihedral after (deg) | iterations | seconds | "
          "boundary displ. | volume change | status | pictures |",
          "|---|---|---|---|---:|---:|---:|---:|---|---|---:|---:|---:|---:|---|---|"]
    for r in rows:
        st = r.get("status", "")
        if is_peer(r) and r.get("reason"):
            st = f"{st}: {r['reason']}" if st in ("done", "unchanged") else f"**{st}**: {r['reason']}"
        elif st != "certified" and r.get("reason"):
            st = f"**{st}**: {r['reason']}"
        elif st != "certified":
            st = f"**{st}**"
        dih_b = f"{f(r.get('dihedral_min_before'), '{:.2f}')}–{f(r.get('dihedral_max_before'), '{:.2f}')}"
        dih_a = (f"{f(r.get('dihedral_min_after'), '{:.2f}')}–{f(r.get('dihedral_max_after'), '{:.2f}')}"
                 if r.get("dihedral_min_after") else "")
        md.append("| " + " | ".join([
            r.get("case", "").split("__")[0],
            # the bracketed note (where the .off came from) stays in table1.csv
            (r.get("generator_cmd") or r.get("generator", "")).split("   [")[0],
            r.get("tool", ""), r.get("keeps_connectivity", ""),
            before_after(r, "vertices"), before_after(r, "tets"),
            f(r.get("k_before"), "{:.1f}"), f(r.get("k_after"), "{:.3f}"), dih_b, dih_a,
            r.get("iterations", ""), f(r.get("seconds"), "{:.1f}"),
            f(r.get("boundary_displacement"), "{:.4f}"), f(r.get("volume_change"), "{:+.4f}"),
            st.replace("|", "/"),
            plots[r["case"]] if not is_peer(r) and r.get("case") in plots else ""]) + " |")
    peers = [r for r in rows if is_peer(r)]
    n = len(rows) - len(peers)
    ok = sum(1 for r in rows if r.get("status") == "certified" and not is_peer(r))
    peer_note = (f" Plus {len(peers)} peer rows (other optimisers on the same meshes; they certify "
                 "no bound: status done / unchanged / error, keeps conn. measured as same vertices "
                 "and same set of tets, vertices/tets shown before→after)." if peers else "")
    md += ["", f"{n} rows, {ok} certified, {n - ok} not certified (not reached, error or timeout).{peer_note} "
           "Boundary displacement: largest move of a boundary vertex over the bounding-box diagonal; "
           "volume change: relative. Dihedral ranges are min–max over all tets.", ""]
    tmp = os.path.join(out, f".table1.md.{os.getpid()}")
    with open(tmp, "w") as fh:
        fh.write("\n".join(md))
    os.replace(tmp, os.path.join(out, "table1.md"))
    print(f"{out}/table1.csv, {out}/table1.md: {n} rows, {ok} certified"
          + (f", {len(peers)} peer rows" if peers else ""))


if __name__ == "__main__":
    main()
