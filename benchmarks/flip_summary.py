"""benchmarks/results/flip.{csv,md} from the runs of benchmarks/flip.sh.

Usage: flip_summary.py TIMES_TSV WORK_DIR OUT_CSV OUT_MD COMMAND
TIMES_TSV rows: id, generator, generator seconds, variant, exit code, wall s, peak RSS KiB,
flips/candidates, flips kept (--fewest-flips). WORK_DIR/<id>.<variant>.csv is tetbound's --report row of that run.
"""

import csv
import sys
from pathlib import Path

from results_files import head_lines, markdown_table, write_csv, write_lines

COLS = ["mesh", "generator", "generator_s", "variant", "exit_code", "status", "flips", "kept", "tets", "k_before", "k_after",
        "dihedral_after", "iterations", "tetbound_s", "wall_s", "peak_rss_mib", "boundary_displacement", "volume_change",
        "bijective", "reason"]


def row(fields, work):
    mesh, gen, gen_s, variant, rc, wall, rss, flips, kept = (fields + [""] * 9)[:9]
    out = {"mesh": mesh, "generator": gen, "generator_s": gen_s, "variant": variant, "exit_code": rc,
           "wall_s": wall, "flips": flips, "kept": kept, "peak_rss_mib": f"{int(rss) / 1024:.0f}" if rss.strip().isdigit() else None}
    report = Path(work) / f"{mesh}.{variant}.csv"
    if not report.exists():
        out["status"] = "timeout" if rc == "124" else "no_row"
        return out
    r = list(csv.DictReader(report.open()))[-1]
    num = lambda k, fmt: fmt.format(float(r[k])) if r.get(k) not in (None, "") else None
    out.update(status=r["status"], tets=r["tets"], k_before=num("k_before", "{:.2f}"), k_after=num("k_after", "{:.4f}"),
               iterations=r["iterations"], tetbound_s=num("seconds", "{:.2f}"),
               boundary_displacement=num("boundary_displacement", "{:.4f}"), volume_change=num("volume_change", "{:+.4f}"),
               bijective=r.get("bijective"), reason=r.get("reason"))
    if r.get("dihedral_min_after"):
        out["dihedral_after"] = f"{float(r['dihedral_min_after']):.1f}-{float(r['dihedral_max_after']):.1f}"
    return out


def main():
    times, work, out_csv, out_md, command = sys.argv[1:6]
    rows = [row(l.rstrip("\n").split("\t"), work) for l in open(times) if l.strip()]
    head = head_lines(command)
    write_csv(Path(out_csv), head, COLS, rows)
    md = ["# 3-2 flips of interior valence-3 edges (`--flip-valence3`, `--fewest-flips`), fast method, free boundary", ""]
    md += [f"- {h}" for h in head]
    md += ["- noflip runs are capped (see command); k_before is the input mesh's, tets the mesh improved (after flips;",
           "  for fewest, the output: the input's count minus the flips kept, and kept 0 means the input's connectivity);",
           "  tetbound_s is tetbound's own time (reading and writing excluded), wall_s the whole process.", ""]
    md += markdown_table([c for c in COLS if c != "generator"], rows)
    md += ["", "Generators: " + "; ".join(sorted({f"{r['mesh']}: {r['generator']}" for r in rows}))]
    write_lines(Path(out_md), md)


if __name__ == "__main__":
    main()
