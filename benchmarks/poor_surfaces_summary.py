"""Summarises benchmarks/poor_surfaces.sh. Usage: poor_surfaces_summary.py WORK RESULTS
REVISION "SURFACES" "CONFIGS"."""
import os, sys

from bench_common import machine, run, stamp, write_csv, write_md_table


def main():
    work, results, rev = sys.argv[1:4]
    surfaces, configs = sys.argv[4].split(), sys.argv[5].split()
    head = ["mesh", "tets", "config", "status", "K after", "wall s", "x free", "vertices added", "flips kept",
            "max deviation", "bijective", "crossings", "reason"]
    rows = []
    ok = {c: 0 for c in configs}
    for s in surfaces:
        free_wall = None
        for c in configs:
            row, rc, wall = run(work, f"{s}~{c}")
            if c == "free":
                free_wall = wall
            ratio = f"{wall / free_wall:.1f}" if free_wall else ""
            if rc == 124 or row is None:
                rows.append([s, "", c, "timeout" if rc == 124 else f"exit {rc}", "", f"{wall:.1f}", ratio] + [""] * 6)
                continue
            good = row["status"] == "certified" and row["bijective"] == "true"
            ok[c] += good
            rows.append([s, row["tets"], c, row["status"], f"{float(row['k_after']):.4f}", f"{wall:.1f}", ratio,
                         row.get("vertices_added", ""), row.get("flips_kept", ""),
                         f"{100 * float(row['max_deviation']):.3f}%", row["bijective"], row["crossings"],
                         row["reason"][:160]])
    date = stamp()
    command = f'CONFIGS="{" ".join(configs)}" bash benchmarks/poor_surfaces.sh'
    write_csv(os.path.join(results, "poor_surfaces.csv"), date, rev, command, head, rows)
    with open(os.path.join(results, "poor_surfaces.md"), "w") as f:
        f.write("# Poor surfaces: TetGen -pq1.2Y meshes at K = 5, free against sliding (0.5%)\n\n")
        f.write(f"- machine: {machine()}\n- date: {date}; git revision {rev}\n")
        f.write(f"- command: `{command}` (one run per cell, under `nice -n 10`, timeout 300 s; "
                "wall = the whole process; x free = wall over the free run's on the same mesh)\n")
        f.write("- max deviation: the output boundary vertices' largest exact distance to the input surface, "
                "over the bounding-box diagonal; bijective: no tet inverted (exact orient3d) and no two output "
                "boundary triangles intersecting\n\n")
        write_md_table(f, head, rows)
        f.write("\nCertified and bijective, of " + str(len(surfaces)) + ": " +
                ", ".join(f"{c} {ok[c]}" for c in configs) + ".\n")


main()
