#!/usr/bin/env python3
"""Turns the raw measurements of benchmarks/run.sh into benchmarks/results/*.{csv,md}.

    python3 benchmarks/summarize.py quality|improve RAW_DIR RESULTS_DIR

Called by run.sh; standard library only. Every output file starts with the machine,
date, git revision and the exact commands (as '# ' comment lines in the CSVs).
"""

import csv
import datetime
import os
import platform
import re
import statistics
import subprocess
import sys
from pathlib import Path


def sh(*cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return ""


def git_revision():
    rev = sh("git", "rev-parse", "--short", "HEAD") or "unknown"
    # dirty = tracked or untracked changes outside benchmarks/ (the benchmark's own
    # files and outputs do not change what is measured)
    status = sh("git", "--no-optional-locks", "status", "--porcelain", "--", ".", ":(exclude)benchmarks")
    return rev + ("-dirty" if status else "")


def machine():
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = "unknown"
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemTotal"):
                kb = int(line.split()[1])
                mem = f"{kb / 1024 / 1024:.1f} GiB ({kb} kB)"
                break
    except OSError:
        pass
    try:
        load = " ".join(open("/proc/loadavg").read().split()[:3])
    except OSError:
        load = "unknown"
    return {
        "nproc": sh("nproc") or str(os.cpu_count()),
        "cpu": cpu,
        "memory": mem,
        "kernel": platform.release(),
        "load": load,
    }


MESHES_USED = {
    "quality": ["elephant_100k", "elephant_1m", "elephant_100k.mesh", "elephant_1m.mesh"],
    "improve": ["eight_20k", "elephant_cgal_20k", "elephant_100k", "elephant_cgal_100k"],
}


def header_lines(title, raw, command_files, notes=(), stem=""):
    m = machine()
    start = raw / f"{stem}.load_start"
    load_start = start.read_text().strip() if start.exists() else "unknown"
    end = raw / f"{stem}.load_end"
    load_end = end.read_text().strip() if end.exists() else m["load"]
    st = raw / f"{stem}.started"
    started = st.read_text().strip() if st.exists() else "unknown"
    lines = [
        title,
        "",
        f"- machine: {m['nproc']} CPUs (nproc), {m['cpu']}, {m['memory']} memory, Linux {m['kernel']}",
        f"- load average (1/5/15 min) at the start of the benchmark: {load_start}; at the end: {load_end} (2 = both cores busy; the machine is shared)",
        f"- date: started {started}, results written {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M:%S UTC')}",
    ]
    build = raw / f"{stem}.build.txt"
    if build.exists():
        lines += [f"- {l.strip()}" for l in build.open() if l.strip()]
    else:
        lines.append(f"- git revision: {git_revision()}")
    lines += [
        f"- toolchain: {sh('rustc', '-V')}; tetgen {tetgen_version()}; {cgal_version()}",
    ]
    lines += [f"- {n}" for n in notes]
    lines += ["", "Commands (run from the repository root):", ""]
    gen = raw / "generators.tsv"
    cmds = []
    if gen.exists():
        used = MESHES_USED.get(stem)
        for l in gen.open():
            if "\t" not in l:
                continue
            mid, c = l.rstrip("\n").split("\t", 1)
            if (used is None or mid in used) and c not in cmds:
                cmds.append(c)
    for f in command_files:
        p = raw / f
        if p.exists():
            for l in p.open():
                l = l.rstrip("\n")
                cmds.append(l.split("\t", 1)[1] if "\t" in l else l)
    return lines, cmds


def tetgen_version():
    out = sh("dpkg-query", "-W", "-f=${Version}", "tetgen")
    return out or "unknown"


def cgal_version():
    try:
        out = subprocess.run(["pipelines/cgal/build/mesh3", "--help"], capture_output=True, text=True).stdout
        m = re.search(r"CGAL Mesh_3 \(([^)]+)\)", out)
        return f"CGAL {m.group(1)} (pipelines/cgal/mesh3)" if m else "CGAL (version unknown)"
    except OSError:
        return "CGAL mesh3 not built"


def write_outputs(results, stem, head, cmds, fields, rows, md_body):
    title_lines = head
    with open(results / f"{stem}.csv", "w", newline="") as f:
        for l in title_lines:
            if l:
                f.write("# " + l.lstrip("# ").lstrip("- ") + "\n")
        for c in cmds:
            f.write("#   " + c + "\n")
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in fields})
    with open(results / f"{stem}.md", "w") as f:
        f.write("\n".join(title_lines) + "\n\n```\n" + "\n".join(cmds) + "\n```\n\n")
        f.write(md_body)


def fmt(x, d=3):
    if x is None or x == "":
        return ""
    if isinstance(x, float):
        return f"{x:.{d}f}"
    return str(x)


def md_table(cols, rows):
    out = ["| " + " | ".join(c for c, _ in cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for r in rows:
        out.append("| " + " | ".join(fn(r) for _, fn in cols) + " |")
    return "\n".join(out) + "\n"


def generators(raw):
    g = {}
    p = raw / "generators.tsv"
    if p.exists():
        for l in p.open():
            if "\t" in l:
                k, v = l.rstrip("\n").split("\t", 1)
                g[k] = v.split("   #")[0].strip()
    return g


# ------------------------------------------------------------------------- quality
def quality(raw, results):
    runs = list(csv.DictReader(open(raw / "quality_runs.csv")))
    phases = []
    if (raw / "quality_phases.csv").exists():
        phases = list(csv.DictReader(open(raw / "quality_phases.csv")))
    gen = generators(raw)
    rows = []
    keys = []
    for r in runs:
        k = (r["mesh"], r["format"])
        if k not in keys:
            keys.append(k)
    for mesh, fmt_ in keys:
        rs = [r for r in runs if (r["mesh"], r["format"]) == (mesh, fmt_)]
        wall = [float(r["wall_s"]) for r in rs]
        rss = [int(r["rss_kb"]) / 1024 for r in rs]
        cpu = [float(r["user_s"]) + float(r["sys_s"]) for r in rs]
        out = list(csv.DictReader(open(raw / f"quality_out.{mesh}.{fmt_}.csv")))[0]
        file = rs[0]["file"]
        g = gen.get(mesh, "") if fmt_ == "tetgen" else gen.get(mesh, "") + "; then " + gen.get(mesh + ".mesh", "")
        row = {
            "mesh": mesh,
            "format": fmt_,
            "file": file,
            "generator": g,
            "vertices": int(out["vertices"]),
            "tets": int(out["tets"]),
            "boundary_faces": int(out["boundary_faces"]),
            "k_max": float(out["k_max"]),
            "dihedral_min": float(out["dihedral_min"]),
            "dihedral_max": float(out["dihedral_max"]),
            "runs": len(rs),
            "failed_runs": sum(1 for r in rs if r["rc"] != "0"),
            "wall_median_s": statistics.median(wall),
            "wall_min_s": min(wall),
            "wall_max_s": max(wall),
            "cpu_median_s": statistics.median(cpu),
            "cpu_over_wall": statistics.median(c / w for c, w in zip(cpu, wall)),
            "rss_median_mib": statistics.median(rss),
            "rss_max_mib": max(rss),
        }
        ph = [p for p in phases if p["mesh"] == file]
        if ph:
            for col in ["file_read_s", "read_s", "topology_s", "quality_s", "summarize_s", "total_s"]:
                v = [float(p[col]) for p in ph]
                row["phase_" + col.replace("_s", "") + "_median_s"] = statistics.median(v)
            row["phase_total_min_s"] = min(float(p["total_s"]) for p in ph)
            row["phase_total_max_s"] = max(float(p["total_s"]) for p in ph)
            row["phase_runs"] = len(ph)
        row["target_1m_under_3s"] = ("yes" if row["wall_median_s"] < 3.0 else "NO") if row["tets"] >= 900_000 else ""
        rows.append(row)
    fields = list(rows[0].keys())
    for r in rows:
        for k in r:
            if k not in fields:
                fields.append(k)

    head, cmds = header_lines(
        "# tetbound benchmark: quality",
        raw,
        ["quality.commands"],
        stem="quality",
        notes=[
            "what: `tetbound quality MESH` end to end (process start to exit: read, validate, topology, per-tet quality, CSV), wall time by `date +%s%N` around `/usr/bin/time -v`, peak RSS from `/usr/bin/time -v`; one untimed warm-up run first (page cache)",
            "target (issue): reading + measuring a 1M-tet mesh in under 3 s end to end",
            "phase split: `benchmarks/quality_phases.rs` (library calls, one process, same order as the CLI); its total excludes process start-up and CSV output",
            "all commands run under `nice -n 10` on a shared machine; times are medians with min and max",
        ],
    )
    body = ["## End to end\n"]
    body.append(md_table(
        [("mesh", lambda r: r["mesh"]), ("format", lambda r: r["format"]), ("tets", lambda r: f"{r['tets']:,}"),
         ("vertices", lambda r: f"{r['vertices']:,}"), ("runs", lambda r: str(r["runs"])),
         ("median s", lambda r: fmt(r["wall_median_s"])), ("min s", lambda r: fmt(r["wall_min_s"])),
         ("max s", lambda r: fmt(r["wall_max_s"])), ("CPU s (median)", lambda r: fmt(r["cpu_median_s"])),
         ("CPU/wall", lambda r: fmt(r["cpu_over_wall"], 2)),
         ("peak RSS MiB (median)", lambda r: fmt(r["rss_median_mib"], 1)),
         ("max K", lambda r: fmt(r["k_max"], 2)),
         ("1M target < 3 s", lambda r: r["target_1m_under_3s"])],
        rows))
    if any("phase_total_median_s" in r for r in rows):
        body.append("\n## Phase split (library, median of %s runs, seconds)\n\n" % rows[0].get("phase_runs", ""))
        body.append("`read` = `tetbound::io::read` (file read + parse + validate + orientation check); "
                    "`file read` = a plain `std::fs::read` of the same file(s), the raw I/O part of `read`; "
                    "`topology` = `Mesh::topology`; `quality` = `quality::mesh_quality`; `summarize` = `quality::summarize`.\n\n")
        body.append(md_table(
            [("mesh", lambda r: r["mesh"]), ("format", lambda r: r["format"]), ("tets", lambda r: f"{r['tets']:,}"),
             ("file read", lambda r: fmt(r.get("phase_file_read_median_s"))),
             ("read", lambda r: fmt(r.get("phase_read_median_s"))),
             ("topology", lambda r: fmt(r.get("phase_topology_median_s"))),
             ("quality", lambda r: fmt(r.get("phase_quality_median_s"))),
             ("summarize", lambda r: fmt(r.get("phase_summarize_median_s"))),
             ("total", lambda r: fmt(r.get("phase_total_median_s"))),
             ("total min-max", lambda r: fmt(r.get("phase_total_min_s")) + "-" + fmt(r.get("phase_total_max_s"))),
             ("quality share", lambda r: f"{100 * r['phase_quality_median_s'] / r['phase_total_median_s']:.0f}%" if r.get("phase_total_median_s") else "")],
            [r for r in rows if "phase_total_median_s" in r]))
    body.append("\nRaw runs: `benchmarks/work/raw/quality_runs.csv`, `benchmarks/work/raw/quality_phases.csv` (not committed).\n")
    write_outputs(results, "quality", head, cmds, fields, rows, "".join(body))


# ------------------------------------------------------------------------- improve
def improve(raw, results):
    runs = list(csv.DictReader(open(raw / "improve_runs.csv")))
    gen = generators(raw)
    mesh_ids = {
        "tetgen_20k_free": "eight_20k",
        "cgal_20k_free": "elephant_cgal_20k",
        "cgal_20k_pin": "elephant_cgal_20k",
        "tetgen_100k_free": "elephant_100k",
        "cgal_100k_free": "elephant_cgal_100k",
    }
    floor = None
    if (raw / "pin_floor.txt").exists():
        floor = float((raw / "pin_floor.txt").read_text().strip())
    cases = []
    for r in runs:
        if r["case"] not in cases:
            cases.append(r["case"])
    rows = []
    iter_rows = []
    for c in cases:
        rs = [r for r in runs if r["case"] == c]
        per = []
        for r in rs:
            rep = list(csv.DictReader(open(r["row"]))) if os.path.exists(r["row"]) else []
            log = list(csv.DictReader(open(r["log"]))) if os.path.exists(r["log"]) else []
            rep = rep[-1] if rep else {}
            for i in log:
                iter_rows.append({"case": c, "run": r["run"], **i})
            per.append({
                "wall": float(r["wall_s"]),
                "cpu_over_wall": (float(r["user_s"]) + float(r["sys_s"])) / float(r["wall_s"]),
                "rss": int(r["rss_kb"]) / 1024,
                "rc": int(r["rc"]),
                "rep": rep,
                "log": log,
                "total": float(rep["seconds"]) if rep else float("nan"),
                "ssvd": sum(float(i["ssvd_seconds"]) for i in log),
                "assembly": sum(float(i["assembly_seconds"]) for i in log),
                "solve": sum(float(i["solve_seconds"]) for i in log),
                "iter_median": statistics.median(float(i["seconds"]) for i in log) if log else float("nan"),
                "ipm": sum(int(i["qp_iterations"]) for i in log),
            })
        med = lambda key: statistics.median(p[key] for p in per)
        first = per[0]
        rep = first["rep"]
        log = first["log"]
        extra = rs[0]["extra"]
        m = re.search(r"--max-iterations (\d+)", extra)
        max_it = int(m.group(1)) if m else 30
        mid = mesh_ids.get(c, "")
        row = {
            "case": c,
            "mesh": rs[0]["mesh"],
            "generator": gen.get(mid, ""),
            "boundary": rep.get("boundary", ""),
            "bound": float(rs[0]["k"]),
            "pinned_floor": floor if c.endswith("_pin") else "",
            "max_iterations": max_it,
            "vertices": int(rep["vertices"]) if rep else "",
            "tets": int(rep["tets"]) if rep else "",
            "runs": len(per),
            "status": ";".join(sorted({p["rep"].get("status", "no report") for p in per})),
            "exit_codes": ";".join(sorted({str(p["rc"]) for p in per})),
            "reason": rep.get("reason", ""),
            "iterations": ";".join(sorted({str(len(p["log"])) for p in per})),
            "total_median_s": med("total"),
            "total_min_s": min(p["total"] for p in per),
            "total_max_s": max(p["total"] for p in per),
            "wall_median_s": med("wall"),
            "cpu_over_wall": med("cpu_over_wall"),
            "iter_median_s": med("iter_median"),
            "ssvd_total_s": med("ssvd"),
            "assembly_total_s": med("assembly"),
            "solve_total_s": med("solve"),
            "solve_share": med("solve") / med("total") if med("total") > 0 else "",
            "qp_unknowns": int(log[0]["qp_unknowns"]) if log else "",
            "qp_rows": int(log[0]["qp_rows"]) if log else "",
            "qp_ipm_iterations_total": med("ipm"),
            "qp_statuses": ";".join(sorted({i["qp_status"] for p in per for i in p["log"]})),
            "k_before": float(rep["k_before"]) if rep else "",
            "k_after": float(rep["k_after"]) if rep else "",
            "dihedral_after": f"{float(rep['dihedral_min_after']):.2f}-{float(rep['dihedral_max_after']):.2f}" if rep else "",
            "boundary_displacement": float(rep["boundary_displacement"]) if rep else "",
            "rss_median_mib": med("rss"),
            "rss_max_mib": max(p["rss"] for p in per),
        }
        if c.endswith("20k_free"):
            row["target_20k_under_30s"] = "yes" if row["total_median_s"] < 30 and "certified" == row["status"] else "NO"
        rows.append(row)
    fields = []
    for r in rows:
        for k in r:
            if k not in fields:
                fields.append(k)

    head, cmds = header_lines(
        "# tetbound benchmark: improve",
        raw,
        ["improve.commands"],
        stem="improve",
        notes=[
            "what: `tetbound improve` with --log (per-iteration SSVD / QP assembly / solve seconds, QP size) and --report (total seconds, iterations, K before/after, status); peak RSS from `/usr/bin/time -v`",
            "target (issue): the ~20K-tet mesh improved to K=5 in under 30 s; the ~100K meshes are measured only, capped with --max-iterations (see max_iterations)",
            "total = tetbound's own `seconds` in the --report row (the projection: excludes reading the input and writing the output); wall = the whole process",
            "per-phase totals are sums over the iterations of one run, median over runs; median s/iteration is the median of the log's per-iteration `seconds`",
            "all commands run under `nice -n 10` on a shared machine; the QP solver is single-threaded, so CPU/wall well below 1 means the run was slowed by other processes",
        ],
    )
    cols = [
        ("case", lambda r: r["case"]), ("tets", lambda r: f"{r['tets']:,}" if r["tets"] != "" else ""),
        ("K", lambda r: fmt(r["bound"], 4)), ("runs", lambda r: str(r["runs"])),
        ("status", lambda r: r["status"]), ("iters", lambda r: r["iterations"]),
        ("total s median (min-max)", lambda r: f"{r['total_median_s']:.1f} ({r['total_min_s']:.1f}-{r['total_max_s']:.1f})"),
        ("wall s", lambda r: fmt(r["wall_median_s"], 1)),
        ("CPU/wall", lambda r: fmt(r["cpu_over_wall"], 2)),
        ("median s/iter", lambda r: fmt(r["iter_median_s"], 2)),
        ("SSVD s", lambda r: fmt(r["ssvd_total_s"], 2)), ("assembly s", lambda r: fmt(r["assembly_total_s"], 2)),
        ("solve s", lambda r: fmt(r["solve_total_s"], 1)),
        ("solve share", lambda r: f"{100 * r['solve_share']:.1f}%" if r["solve_share"] != "" else ""),
        ("QP unknowns x rows", lambda r: f"{r['qp_unknowns']:,} x {r['qp_rows']:,}" if r["qp_unknowns"] != "" else ""),
        ("IPM iters (sum)", lambda r: fmt(r["qp_ipm_iterations_total"], 0)),
        ("K before -> after", lambda r: f"{r['k_before']:.3f} -> {r['k_after']:.4f}" if r["k_before"] != "" else ""),
        ("peak RSS MiB", lambda r: fmt(r["rss_median_mib"], 0)),
    ]
    body = ["## Summary\n\n", md_table(cols, rows)]
    t = [r for r in rows if "target_20k_under_30s" in r]
    if t:
        body.append("\n20K target (certified K=5 in under 30 s): " +
                    ", ".join(f"{r['case']} {r['target_20k_under_30s']} ({r['total_median_s']:.1f} s)" for r in t) + "\n")
    if floor is not None:
        body.append(f"\nPinned run: floor {floor} (from the K=5 `--pin-boundary` error), asked K = floor x 1.05.\n")
    for r in rows:
        if r["reason"]:
            body.append(f"\n{r['case']}: not reached: {r['reason']}\n")
    body.append("\n## Per iteration (run 1 of each case)\n\n")
    icols = [("case", lambda i: i["case"]), ("iter", lambda i: i["iteration"]),
             ("Dist", lambda i: f"{float(i['dist']):.3e}"), ("max K", lambda i: f"{float(i['max_k']):.4f}"),
             ("over K", lambda i: i["tets_over_bound"]), ("inverted", lambda i: i["inverted"]),
             ("SSVD s", lambda i: f"{float(i['ssvd_seconds']):.3f}"), ("assembly s", lambda i: f"{float(i['assembly_seconds']):.3f}"),
             ("solve s", lambda i: f"{float(i['solve_seconds']):.2f}"), ("s", lambda i: f"{float(i['seconds']):.2f}"),
             ("QP status", lambda i: i["qp_status"]), ("IPM iters", lambda i: i["qp_iterations"])]
    body.append(md_table(icols, [i for i in iter_rows if i["run"] == "1"]))
    body.append("\nAll iterations of all runs: `improve_iterations.csv`. Raw logs: `benchmarks/work/improve/` (not committed).\n")
    write_outputs(results, "improve", head, cmds, fields, rows, "".join(body))
    if iter_rows:
        ifields = list(iter_rows[0].keys())
        with open(results / "improve_iterations.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=ifields, lineterminator="\n")
            w.writeheader()
            w.writerows(iter_rows)


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("quality", "improve"):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    raw, results = Path(sys.argv[2]), Path(sys.argv[3])
    results.mkdir(parents=True, exist_ok=True)
    {"quality": quality, "improve": improve}[sys.argv[1]](raw, results)


if __name__ == "__main__":
    main()
