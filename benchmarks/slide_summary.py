#!/usr/bin/env python3
"""Turns the rows of benchmarks/slide.sh into benchmarks/results/slide.{csv,md}.

    python3 benchmarks/slide_summary.py WORK_DIR RESULTS_DIR COMMAND

WORK_DIR/rows/MESH@MODE.csv are tetbound's own --report rows; WORK_DIR/pipeline/meshes
holds each mesh's generator command (MESH.cmd). Standard library only.
"""

import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from results_files import head_lines, write_csv, write_lines  # noqa: E402

MODES = ["free", "pin", "pin-floor", "slide-0.002", "slide-0.005", "slide-0.02", "slide-0.005-smooth"]
COLS = ["mesh", "mode", "bound", "status", "tets", "k_before", "k_after", "iterations", "seconds",
        "max_deviation", "max_excess_mid_run", "mean_deviation", "hausdorff", "hausdorff_resolution", "volume_change",
        "bijective", "crossings", "vertices_added", "flips_kept", "surface_splits", "boundary_tets", "boundary_tets_k",
        "frozen_tets", "frozen_k",
        "reason", "generator_cmd"]


def load(work):
    rows = []
    for p in sorted((work / "rows").glob("*.csv")):
        mesh, mode = p.stem.split("@")
        with open(p) as f:
            r = list(csv.DictReader(f))
        if not r:
            continue
        r = r[-1]
        r["mesh"], r["mode"] = mesh, mode
        cmd = work / "pipeline" / "meshes" / f"{mesh}.cmd"
        r["generator_cmd"] = cmd.read_text().splitlines()[0] if cmd.exists() else ""
        r["max_excess_mid_run"] = mid_run_excess(work / "logs" / f"{p.stem}.iterations.csv", r)
        rows.append(r)
    key = {m: i for i, m in enumerate(MODES)}
    rows.sort(key=lambda r: (r["mesh"], key.get(r["mode"], 99)))
    return rows


def mid_run_excess(log, row):
    """The farthest any sliding vertex strayed outside its set during the run, over the
    bounding-box diagonal (from tetbound's --log)."""
    try:
        with open(log) as f:
            worst = max((float(r["slide_excess"]) for r in csv.DictReader(f)), default=0.0)
        return worst / float(row["bbox_diagonal"])
    except (OSError, KeyError, ValueError, ZeroDivisionError):
        return ""


def pct(x):
    try:
        return f"{100 * float(x):.3f}%"
    except (TypeError, ValueError):
        return ""


def num(x, fmt):
    try:
        return fmt.format(float(x))
    except (TypeError, ValueError):
        return ""


def main():
    work, out, command = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
    rows = load(work)
    head = head_lines(command)
    write_csv(out / "slide.csv", head, COLS, rows)

    md = ["# Sliding boundary: K reached versus boundary deviation", ""] + [f"- {h}" for h in head] + [
        "",
        "K reached = max K of the final map (certified rows: every tet K <= bound, none inverted, "
        "every boundary vertex within the deviation bound of the input surface). Deviation = "
        "largest distance of an output boundary vertex to the input surface; Hausdorff = sampled "
        "symmetric Hausdorff distance between the boundaries; both over the bounding-box diagonal. "
        "A pinned run below its floor is refused up front (K stays the input's). Beyond band "
        "mid-run: the farthest a sliding vertex strayed outside its set during the iterations "
        "(the fast method keeps the band as a penalty term; the final map is snapped onto the "
        "exact sets and certified again). Vertices added and flips kept: the connectivity help a "
        "sliding run's second try took (interior vertices in all-boundary tets, 3-2 flips); 0 when "
        "the input's connectivity sufficed or the run failed.",
        "",
        "| mesh | mode | bound K | status | tets | K before | K reached | deviation | beyond band mid-run | Hausdorff | volume | bijective | vertices added | flips kept | iterations | seconds |",
        "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|"]
    for r in rows:
        status = r.get("status", "")
        if status != "certified":
            status = f"**{status}**"
        md.append("| " + " | ".join([
            r["mesh"], r["mode"], num(r.get("bound"), "{:.2f}"), status, r.get("tets", ""), num(r.get("k_before"), "{:.1f}"),
            num(r.get("k_after"), "{:.3f}"), pct(r.get("max_deviation")),
            pct(r.get("max_excess_mid_run")) if r["mode"].startswith("slide") else "", pct(r.get("hausdorff")),
            pct(r.get("volume_change")), r.get("bijective", ""), r.get("vertices_added", ""),
            r.get("flips_kept", ""), r.get("iterations", ""),
            num(r.get("seconds"), "{:.1f}")]) + " |")
    md += ["", "Reasons for rows not certified:", ""]
    for r in rows:
        if r.get("status") != "certified" and r.get("reason"):
            md.append(f"- {r['mesh']} {r['mode']}: {r['reason']}")
    md += ["", "Generators:", ""]
    seen = set()
    for r in rows:
        if r["mesh"] not in seen and r.get("generator_cmd"):
            seen.add(r["mesh"])
            md.append(f"- {r['mesh']}: `{r['generator_cmd']}`")
    write_lines(out / "slide.md", md)
    print(f"{out}/slide.csv, {out}/slide.md: {len(rows)} rows")


if __name__ == "__main__":
    main()
