"""benchmarks/results/table2_qp.{csv,md} from benchmarks/table2_qp.sh's rows and traces.

Per run: the QPs taken, the first QP after which every tet was within the bound (the
paper's "penetrated the bounded-distortion space"), and the largest max K on the way
(the oscillation). Standard library only.
"""

import csv
import re
import sys
from pathlib import Path

from results_files import head_lines, markdown_table, write_csv, write_lines

ROW = ["k", "constraints", "steps", "n", "vertices", "tets", "method", "status", "iterations", "total_s",
       "per_iteration_s", "ssvd_s", "solve_s", "setup_s", "max_k", "dist_to_source", "peak_rss_mib"]
COLS = ["tets", "k", "constraints", "steps", "status", "iterations", "first_inside", "worst_k_on_the_way",
        "max_k", "dist_to_source", "total_s", "per_iteration_s"]
TRACE = re.compile(r"iteration (\d+): max K (\S+), (\d+) over, (\d+) inverted")


def trace_of(work: Path, r):
    """(first iteration with no tet over the bound or inverted, largest max K), from the trace."""
    path = work / f"n{r['n']}-k{r['k']}-{r['constraints']}-{r['steps']}.trace"
    first, worst = None, None
    for line in path.read_text().splitlines() if path.exists() else []:
        m = TRACE.match(line)
        if not m:
            continue
        k, over, inverted = float(m.group(2)), int(m.group(3)), int(m.group(4))
        worst = k if worst is None else max(worst, k)
        if first is None and over == 0 and inverted == 0:
            first = int(m.group(1))
    return first, worst


def main():
    work, knobs = Path(sys.argv[1]), sys.argv[2]
    rows = []
    for values in csv.reader(open(work / "rows.csv")):
        r = dict(zip(ROW, values))
        r["first_inside"], worst = trace_of(work, r)
        r["worst_k_on_the_way"] = None if worst is None else f"{worst:.4g}"
        rows.append(r)
    results = Path("benchmarks/results")
    head = head_lines(f"bash benchmarks/table2_qp.sh ({knobs})")
    write_csv(results / "table2_qp.csv", head, COLS, rows)
    lines = ["# Algorithm 1 on the paper's Table-2 map: QPs against K, the rows per tet and the step", ""]
    lines += [f"- {h}" for h in head]
    lines += ["- first_inside: the first QP after which no tet was over the bound or inverted (the paper counts to",
              "  there: \"penetrated the bounded-distortion space after 5 iterations\"); iterations also wait for",
              "  Dist(Psi^{n+1}, Psi^n) < 1e-4; worst_k_on_the_way: the largest max K after any QP",
              "- steps: full = every QP's full step (Algorithm 1 as printed); controlled = the half or quarter",
              "  step where the full one leaves more tets inverted or a higher max K (`Settings::step_control`)",
              "- paper (Table 2, K not stated): 384 tets 6 QPs, 2K 6, 4K 7, 8K 6, 20K 6, 40K 6, 83K 6", ""]
    lines += markdown_table(COLS, rows)
    write_lines(results / "table2_qp.md", lines)


if __name__ == "__main__":
    main()
