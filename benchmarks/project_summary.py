"""Summarises benchmarks/project.sh's runs: WORK/rows/NAME.csv (the --report row),
WORK/rows/NAME.check (check_map.py's verdict) and WORK/logs/NAME.log.

Usage: project_summary.py WORK OUT_PREFIX   (writes OUT_PREFIX.csv and OUT_PREFIX.md)"""
import csv
import glob
import os
import subprocess
import sys
import time

from bench_common import machine, run, write_md_table

PAPER = {384: (6, 1.8), 2058: (6, 10), 4374: (7, 26), 7986: (6, 48), 20250: (6, 147), 41154: (6, 325), 82944: (6, 935)}


def main(work, out):
    names = sorted(os.path.basename(p)[:-4] for p in glob.glob(os.path.join(work, "logs", "*.log")))
    order = {"table2": 0, "isometric": 1, "tangle": 2, "twist": 3, "flatten": 4}
    def key(n):
        parts = n.split("-")
        size = int(parts[1][1:]) if parts[0] in ("table2", "isometric") else 0
        return (order.get(parts[0], 9), size, n)

    names.sort(key=key)
    rows = []
    for name in names:
        row, rc, wall = run(work, name)
        check_path = os.path.join(work, "rows", name + ".check")
        check = open(check_path).read().strip() if os.path.exists(check_path) else ""
        r = row or {}
        rows.append({
            "case": name, "exit": rc, "wall_s": f"{wall:.2f}", "status": r.get("status", ""),
            "vertices": r.get("vertices", ""), "tets": r.get("tets", ""), "pinned": r.get("pinned", ""),
            "inverted_before": r.get("inverted_before", ""), "k_before": r.get("k_before", ""),
            "k_after": r.get("k_after", ""), "sigma_after": f"[{float(r['sigma_min_after']):.3f}, {float(r['sigma_max_after']):.3f}]" if r else "",
            "dist_to_source": f"{float(r['dist_to_source']):.4f}" if r else "", "lowest_k": fmt(r.get("lowest_k", "")),
            "runs": r.get("runs", ""), "iterations": r.get("iterations", ""), "seconds": f"{float(r['seconds']):.3f}" if r else "",
            "bijective": r.get("bijective", ""), "reason": r.get("reason", "")[:120], "check": check,
        })
    revision = os.path.join(work, "revision")
    if os.path.exists(revision):
        rev = open(revision).read().strip() + " (the binary's)"
    else:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    stamp = f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; git {rev}; {machine()}"
    with open(out + ".csv", "w", newline="") as f:
        f.write(f"# {stamp}\n# command: bash benchmarks/project.sh\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(out + ".md", "w") as f:
        f.write("# `tetbound project`: Table 2, untangling, twists (K = 5)\n\n")
        f.write(f"- {stamp}\n- command: `bash benchmarks/project.sh`; every output checked by "
                "benchmarks/check_map.py (exact orient3d, numpy SVD, pins bit for bit)\n\n")
        f.write("## Table 2 (free boundary; the paper: MATLAB quadprog, one process, 3.4 GHz i7)\n\n")
        t2 = [r for r in rows if r["case"].startswith("table2")]
        write_md_table(f, ["case", "tets", "status", "K before", "K after", "Dist", "iterations", "seconds",
                           "paper iterations / s", "bijective", "check"],
                       [[r["case"], r["tets"], r["status"], fmt(r["k_before"]), fmt(r["k_after"]), r["dist_to_source"],
                         r["iterations"], r["seconds"], "%s / %s" % PAPER.get(int(r["tets"] or 0), ("", "")),
                         r["bijective"], r["check"][:2]] for r in t2])
        iso = [r for r in rows if r["case"].startswith("isometric")]
        f.write("\n## Bounded isometric distortion S = 3 on the Table-2 map (--isometric 3: every sigma in [1/3, 3])\n\n")
        write_md_table(f, ["case", "tets", "status", "K after", "sigma", "Dist", "iterations", "seconds", "bijective", "check"],
                       [[r["case"], r["tets"], r["status"], fmt(r["k_after"]), r["sigma_after"], r["dist_to_source"],
                         r["iterations"], r["seconds"], r["bijective"], r["check"]] for r in iso])
        for title, prefix in [("Untangling (--pin-boundary)", "tangle"), ("Twist 90 degrees, ends pinned (--pin)", "twist"),
                              ("2D: flattened disks (3000 triangles; `tets` counts triangles, `inverted` flipped ones)", "flatten")]:
            f.write(f"\n## {title}\n\n")
            sel = [r for r in rows if r["case"].startswith(prefix)]
            write_md_table(f, ["case", "tets", "pinned", "inverted before", "status", "K after", "sigma", "Dist",
                               "lowest K", "runs", "iterations", "seconds", "bijective", "check", "reason"],
                           [[r["case"], r["tets"], r["pinned"], r["inverted_before"], r["status"], fmt(r["k_after"]),
                             r["sigma_after"], r["dist_to_source"], r["lowest_k"], r["runs"], r["iterations"],
                             r["seconds"], r["bijective"], r["check"] if prefix == "flatten" else r["check"][:2],
                             r["reason"]] for r in sel])


def fmt(x):
    try:
        return f"{float(x):.4f}"
    except ValueError:
        return x


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(__file__))
    main(sys.argv[1], sys.argv[2])
