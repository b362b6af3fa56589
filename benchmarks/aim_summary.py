"""benchmarks/results/aim.{csv,md} from benchmarks/aim.sh's runs.

Usage: aim_summary.py RUNS_TSV SCALE_CSV OUT_CSV OUT_MD COMMAND
RUNS_TSV rows: case, aim, run, wall seconds, Dist to the input. SCALE_CSV gives each case's
Algorithm 1 Dist (qp_dist).
"""

import csv
import statistics
import sys
from pathlib import Path

from results_files import head_lines, markdown_table, write_csv, write_lines

COLS = ["case", "aim", "runs", "wall_s_median", "wall_s_min", "wall_s_max", "dist_fast", "dist_qp", "ratio_fast_over_qp"]


def main():
    runs_tsv, scale_csv, out_csv, out_md, command = sys.argv[1:6]
    qp = {r["case"]: r["qp_dist"] for r in csv.DictReader(l for l in open(scale_csv) if not l.startswith("#"))}
    groups = {}
    for line in open(runs_tsv):
        case, aim, _, wall, dist = line.rstrip("\n").split("\t")
        groups.setdefault((case, aim), []).append((float(wall), float(dist)))
    rows = []
    for (case, aim), v in groups.items():
        walls = [w for w, _ in v]
        dist = v[0][1]
        q = float(qp[case]) if qp.get(case) else None
        rows.append({"case": case, "aim": aim, "runs": len(v), "wall_s_median": f"{statistics.median(walls):.2f}",
                     "wall_s_min": f"{min(walls):.2f}", "wall_s_max": f"{max(walls):.2f}", "dist_fast": f"{dist:.5f}",
                     "dist_qp": f"{q:.5f}" if q else None, "ratio_fast_over_qp": f"{dist / q:.3f}" if q else None})
    head = head_lines(command)
    write_csv(Path(out_csv), head, COLS, rows)
    md = ["# Fast method: Dist to the input against --aim (K = 5, free boundary)", ""]
    md += [f"- {h}" for h in head]
    md += ["- Dist of the fast result is the same in every run (deterministic); Algorithm 1's Dist is from",
           "  benchmarks/results/scale.csv. Target (issue 5): ratio <= 1.25.", ""]
    md += markdown_table(COLS, rows)
    write_lines(Path(out_md), md)


if __name__ == "__main__":
    main()
