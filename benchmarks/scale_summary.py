#!/usr/bin/env python3
"""Turns the measurements of benchmarks/scale.sh into benchmarks/results/scale.{csv,md}.

    python3 benchmarks/scale_summary.py WORK_DIR RESULTS_DIR COMMAND

WORK_DIR/times.tsv: "name<TAB>wall s<TAB>peak RSS KB<TAB>exit code" per timed command
(name = CASE@STEP); WORK_DIR/rows/CASE@RUN.csv: tetbound's --report rows;
WORK_DIR/generators.tsv: the generator command per case. Standard library only.
"""

import csv
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from results_files import head_lines, write_csv, write_lines  # noqa: E402

COLS = ["case", "generator", "tets", "generate_s", "tetgen_rO_s", "tetgen_rO_keeps_connectivity",
        "free_status", "free_k_after", "free_iterations", "free_s", "free_rss_mib", "free_dist",
        "pin_bound", "pin_status", "pin_k_after", "pin_s",
        "qp_status", "qp_s", "qp_dist", "dist_ratio_fast_over_qp",
        "free_over_generate", "free_over_tetgen_rO"]


def row(path):
    try:
        with open(path) as f:
            r = list(csv.DictReader(f))
        return r[-1] if r else {}
    except OSError:
        return {}


def fl(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def ended(rc):
    """How a run without a report row ended, from its exit code."""
    return {"": "", "124": "timeout", "143": "killed"}.get(rc, f"exit {rc}")


def same_connectivity(a_ele, b_ele):
    """True when two TetGen .ele files list the same set of tets (as vertex sets)."""
    def tets(p):
        out = set()
        with open(p) as f:
            lines = [l.split("#")[0].split() for l in f]
        lines = [l for l in lines if l]
        for l in lines[1:]:
            out.add(tuple(sorted(int(x) for x in l[1:5])))
        return out
    try:
        return tets(a_ele) == tets(b_ele)
    except OSError:
        return None


def main():
    work, out, command = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
    # results file stem, and what the fast runs did besides (FLIPS=1: scale_flips)
    stem = sys.argv[4] if len(sys.argv) > 4 else "scale"
    variant = ", after 3-2 flips of interior valence-3 edges (--flip-valence3)" if stem != "scale" else ""
    times = {}
    for line in open(work / "times.tsv"):
        name, wall, rss, rc = (line.rstrip("\n").split("\t") + ["", "", ""])[:4]
        times[name] = (fl(wall), fl(rss), rc)
    gens = dict(l.rstrip("\n").split("\t", 1) for l in open(work / "generators.tsv") if "\t" in l)
    rows = []
    for case, gen in gens.items():
        free, pin, qp = (row(work / "rows" / f"{case}@{r}.csv") for r in ("fast-free", "fast-pin", "qp-free"))
        t = lambda step: times.get(f"{case}@{step}", (None, None, ""))
        gen_s, tg_s, free_t, pin_t, qp_t = t("generate")[0], t("tetgen-rO")[0], t("fast-free"), t("fast-pin")[0], t("qp-free")[0]
        peer = work / "meshes" / f"{case}.peer"
        keeps = same_connectivity(peer / f"{case}.1.ele", peer / f"{case}.2.ele")
        r = {
            "case": case, "generator": gen, "tets": free.get("tets") or pin.get("tets", ""),
            "generate_s": gen_s, "tetgen_rO_s": tg_s,
            "tetgen_rO_keeps_connectivity": "" if keeps is None else ("yes" if keeps else "no"),
            "free_status": free.get("status") or ended(free_t[2]),
            "free_k_after": free.get("k_after", ""), "free_iterations": free.get("iterations", ""),
            "free_s": free_t[0], "free_rss_mib": free_t[1] / 1024 if free_t[1] else None,
            "free_dist": free.get("dist_to_input", ""),
            "pin_bound": pin.get("bound", ""), "pin_status": pin.get("status", ""),
            "pin_k_after": pin.get("k_after", ""), "pin_s": pin_t,
            "qp_status": qp.get("status") or ended(t("qp-free")[2]), "qp_s": qp_t, "qp_dist": qp.get("dist_to_input", ""),
        }
        fd, qd = fl(r["free_dist"]), fl(r["qp_dist"])
        r["dist_ratio_fast_over_qp"] = fd / qd if fd and qd and qp.get("status") == "certified" else None
        r["free_over_generate"] = free_t[0] / gen_s if free_t[0] and gen_s else None
        r["free_over_tetgen_rO"] = free_t[0] / tg_s if free_t[0] and tg_s else None
        rows.append(r)
    # fitted exponent of the free fast run's wall time against tets (log-log least squares)
    # over the certified runs only: a run that ends at its iteration cap measures the cap
    pts = [(math.log(fl(r["tets"])), math.log(r["free_s"])) for r in rows if fl(r["tets"]) and r["free_s"] and r["free_status"] == "certified"]
    exponent = None
    if len(pts) >= 2:
        mx = sum(p[0] for p in pts) / len(pts)
        my = sum(p[1] for p in pts) / len(pts)
        sxx = sum((p[0] - mx) ** 2 for p in pts)
        exponent = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx > 0 else None
    head = head_lines(command)
    fmt = lambda v, f: "" if v in (None, "") else (f.format(v) if isinstance(v, float) else (f.format(float(v)) if fl(v) is not None else str(v)))
    write_csv(out / f"{stem}.csv", head, COLS, rows)
    md = [f"# Mesh improvement at scale (K = 5, fast method{variant})", ""] + [f"- {h}" for h in head] + [
        "",
        "Wall times end to end (reading and writing included), one run each, niced, on a shared machine. "
        "free: free boundary; pin: pinned boundary at 1.05 x the floor of its all-boundary tets. "
        "qp: Algorithm 1 for comparison of Dist to the input (ratio = fast Dist / qp Dist). "
        "tetgen -rO9/7 is TetGen's own optimiser on the same mesh (without -q it does not refine).",
        "",
        "| case | tets | generate s | tetgen -rO s | free: status | K after | iters | s | peak MiB | Dist | pin: K | status | s | qp: status | s | Dist fast/qp | free / generate | free / tetgen -rO |",
        "|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---|---:|---|---:|---:|---:|---:|"]
    for r in rows:
        md.append("| " + " | ".join([
            r["case"], str(r["tets"]), fmt(r["generate_s"], "{:.1f}"), fmt(r["tetgen_rO_s"], "{:.1f}"),
            r["free_status"], fmt(r["free_k_after"], "{:.3f}"), str(r["free_iterations"]), fmt(r["free_s"], "{:.1f}"),
            fmt(r["free_rss_mib"], "{:.0f}"), fmt(r["free_dist"], "{:.4f}"),
            fmt(r["pin_bound"], "{:.2f}"), r["pin_status"], fmt(r["pin_s"], "{:.1f}"),
            r["qp_status"], fmt(r["qp_s"], "{:.1f}"), fmt(r["dist_ratio_fast_over_qp"], "{:.2f}"),
            fmt(r["free_over_generate"], "{:.2f}"), fmt(r["free_over_tetgen_rO"], "{:.2f}")]) + " |")
    md += ["", f"Fitted exponent of free-run time against tets (log-log least squares over the {len(pts)} certified free runs): "
           + (f"{exponent:.2f}" if exponent is not None else "n/a"), "", "Generators:", ""]
    md += [f"- {c}: `{g}`" for c, g in gens.items()]
    write_lines(out / f"{stem}.md", md)
    print(f"{out}/{stem}.csv, {out}/{stem}.md: {len(rows)} cases")


if __name__ == "__main__":
    main()
