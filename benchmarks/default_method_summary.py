"""Summarises benchmarks/default_method.sh: one table row per mesh and boundary mode,
Algorithm 1 (qp) beside the fast method, from tetbound's own report rows and the wall
times the script logged. Usage: default_method_summary.py WORK RESULTS REVISION MESH..."""
import os, sys

from bench_common import machine, run, stamp, write_csv, write_md_table


def cell(row, rc, wall):
    if rc == 124:
        return ["timeout", f"> {wall:.0f}", "", "", ""]
    if row is None:
        return [f"exit {rc}", f"{wall:.1f}", "", "", ""]
    return [row["status"], f"{wall:.1f}", f"{float(row['k_after']):.4f}", f"{float(row['dist_to_input']):.3g}" if row["dist_to_input"] else "",
            f"{100 * float(row['boundary_displacement']):.2f}%" if row["boundary_displacement"] else ""]


def main():
    work, results, rev, meshes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    out_rows = []
    for mesh in meshes:
        base = os.path.splitext(os.path.basename(mesh))[0]
        for mode in ("free", "pin"):
            if not os.path.exists(os.path.join(work, "logs", f"{base}~{mode}~qp.log")):
                continue
            qp, fast = run(work, f"{base}~{mode}~qp"), run(work, f"{base}~{mode}~fast")
            tets = (qp[0] or fast[0] or {}).get("tets", "")
            k = (qp[0] or fast[0] or {}).get("bound", "")
            ratio = qp[2] / fast[2] if fast[2] > 0 else float("nan")
            out_rows.append([base, tets, mode, k] + cell(*qp) + cell(*fast) + [f"{ratio:.1f}"])
    head = ["mesh", "tets", "boundary", "K", "qp status", "qp wall s", "qp K after", "qp Dist", "qp boundary displ.",
            "fast status", "fast wall s", "fast K after", "fast Dist", "fast boundary displ.", "qp/fast wall"]
    date = stamp()
    write_csv(os.path.join(results, "default_method.csv"), date, rev, "bash benchmarks/default_method.sh", head, out_rows)
    qp_ok = sum(r[4] == "certified" for r in out_rows)
    fast_ok = sum(r[9] == "certified" for r in out_rows)
    only_qp = [f"{r[0]} ({r[2]})" for r in out_rows if r[4] == "certified" and r[9] != "certified"]
    only_fast = [f"{r[0]} ({r[2]})" for r in out_rows if r[9] == "certified" and r[4] != "certified"]
    both = sorted(float(r[14]) for r in out_rows if r[4] == "certified" and r[9] == "certified")
    med = both[len(both) // 2] if both else float("nan")
    dists = sorted(float(r[12]) / float(r[7]) for r in out_rows
                   if r[4] == "certified" and r[9] == "certified" and r[7] and float(r[7]) > 0)
    dmed = dists[len(dists) // 2] if dists else float("nan")
    with open(os.path.join(results, "default_method.md"), "w") as f:
        f.write("# Default method: Algorithm 1 (qp) against the fast method\n\n")
        f.write(f"- machine: {machine()}\n- date: {date}; git revision {rev}\n")
        f.write("- command: `bash benchmarks/default_method.sh` (one run per cell, same binary, same session, "
                "under `nice -n 10`; wall = the whole process; timeout 150 s)\n")
        f.write("- Dist: the paper's Dist (Section 3, volume-normalised) from the output map to the input, the report "
                "row's dist_to_input; boundary displ.: largest boundary "
                "vertex move over the bounding-box diagonal\n\n")
        write_md_table(f, head, out_rows)
        f.write(f"\n{len(out_rows)} cases: qp certified {qp_ok}, fast certified {fast_ok}. "
                f"Certified by qp only: {', '.join(only_qp) or 'none'}. Certified by fast only: {', '.join(only_fast) or 'none'}. "
                f"Where both certify, the median qp/fast wall-time ratio is {med:.1f} ({len(both)} cases), and the "
                f"median fast/qp ratio of Dist to the input is {dmed:.2f} ({len(dists)} cases with qp Dist > 0).\n")


main()
