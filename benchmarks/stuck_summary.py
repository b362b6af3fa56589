"""Summarises benchmarks/stuck.sh. Usage: stuck_summary.py WORK RESULTS REVISION "SURFACES"
"CONFIGS" [BEFORE_BIN]."""
import os, sys

from bench_common import machine, run, stamp, write_csv, write_md_table


def main():
    work, results, rev = sys.argv[1:4]
    surfaces, configs = sys.argv[4].split(), sys.argv[5].split()
    before = sys.argv[6] if len(sys.argv) > 6 else ""
    head = ["mesh", "tets", "config", "status", "K after", "iterations", "wall s", "x flip", "flips kept", "reason"]
    rows = []
    for s in surfaces:
        runs = {c: run(work, f"{s}~{c}") for c in configs}
        flip_wall = runs["flip"][2] if runs["flip"][1] in (0, 3) else None
        for c in configs:
            row, rc, wall = runs[c]
            ratio = f"{wall / flip_wall:.1f}" if flip_wall else ""
            if rc == 124 or row is None:
                rows.append([s, "", c, "timeout" if rc == 124 else f"exit {rc}", "", "", f"{wall:.1f}", ratio, "", ""])
                continue
            rows.append([s, row["tets"], c, row["status"], f"{float(row['k_after']):.4f}", row["iterations"],
                         f"{wall:.1f}", ratio, row.get("flips_kept", ""), row["reason"][:150]])
    date = stamp()
    command = "bash benchmarks/stuck.sh" if not before else f"BEFORE_BIN={before} bash benchmarks/stuck.sh"
    write_csv(os.path.join(results, "stuck.csv"), date, rev, command, head, rows)
    with open(os.path.join(results, "stuck.md"), "w") as f:
        f.write("# Default flags on TetGen -pq1.2 meshes: how soon an honest failure comes\n\n")
        f.write(f"- machine: {machine()}\n- date: {date}; git revision {rev} (uncommitted changes may be in)\n")
        f.write(f"- command: `{command}` (one run per cell, same session, under `nice -n 10`, timeout 300 s; "
                "wall = the whole process; x flip = wall over the --flip-valence3 run's on the same mesh)\n")
        f.write("- default: free boundary, fast method, connectivity kept; flip: --flip-valence3")
        f.write("; before: the same flags with the binary given as BEFORE_BIN\n\n" if before else "\n\n")
        write_md_table(f, head, rows)


main()
