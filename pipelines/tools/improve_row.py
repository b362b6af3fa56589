#!/usr/bin/env python3
"""Run one `tetbound improve` and always leave exactly one Table-1 row.

Usage: improve_row.py --row ROW.csv --case CASE --generator GEN --cmd-file MESH.cmd
                      [--timeout SECONDS] -- TETBOUND improve IN -o OUT ... (no --report)

tetbound's own --report row (written even when the bound is not reached) is
prefixed with: case, generator, generator_cmd, tool, keeps_connectivity,
exit_code, status_detail. When tetbound fails without a report row (bad
input, crash, timeout) a row is written here with status `error` or
`timeout` and the last stderr line as reason. The row is written to a
temporary file and renamed into place, so ROW.csv exists only when complete.
This script exits 0 whenever it wrote a row, so `make` carries on and the
failure is visible in the table instead of missing from it.
"""
import argparse
import csv
import os
import subprocess
import sys
import time

TB_COLS = ["mesh", "status", "reason", "bound", "boundary", "vertices", "tets", "k_before",
           "k_after", "dihedral_min_before", "dihedral_max_before", "dihedral_min_after",
           "dihedral_max_after", "inverted_before", "inverted_after", "iterations", "seconds",
           "dist_to_input", "boundary_displacement", "volume_change", "frozen_tets", "frozen_k",
           "deviation_bound", "max_deviation", "mean_deviation", "hausdorff", "hausdorff_resolution",
           "bijective", "crossings", "boundary_tets", "boundary_tets_k", "bbox_diagonal",
           "surface_k_before", "surface_k_after", "surface_angle_min_before", "surface_angle_min_after",
           "method", "flips_kept", "vertices_added", "version"]
EXTRA = ["case", "generator", "generator_cmd", "tool", "keeps_connectivity", "exit_code"]
COLS = EXTRA + TB_COLS


def write_row(path, row, cols=COLS):
    """Writes one row (with header) under a temporary name and renames it to path."""
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerow({c: row.get(c, "") for c in cols})
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--row", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--generator", required=True)
    ap.add_argument("--cmd-file", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--timeout", type=float, default=0)
    ap.add_argument("--mesh", required=True)
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.cmd[1:] if a.cmd and a.cmd[0] == "--" else a.cmd
    report = f"{a.row}.report.{os.getpid()}"
    if os.path.exists(report):
        os.remove(report)
    gen_cmd = open(a.cmd_file).read().strip().splitlines()[0] if os.path.exists(a.cmd_file) else ""
    if not os.path.exists(a.mesh):
        txt = open(a.cmd_file).read().strip().splitlines() if os.path.exists(a.cmd_file) else []
        fail = [l for l in txt if l.startswith("FAILED")]
        write_row(a.row, {"case": a.case, "generator": a.generator, "generator_cmd": gen_cmd,
                          "tool": "tetbound", "keeps_connectivity": "yes", "exit_code": "",
                          "mesh": a.mesh, "status": "generator_failed",
                          "reason": fail[0] if fail else "no mesh produced"})
        print(f"{a.case}: generator_failed")
        return 0
    full = cmd + ["--report", report]
    t0 = time.monotonic()
    logtmp = f"{a.log}.tmp.{os.getpid()}"
    with open(logtmp, "w") as log:
        log.write("# " + " ".join(full) + "\n")
        log.flush()
        try:
            rc = subprocess.run(full, stdout=log, stderr=subprocess.STDOUT,
                                timeout=a.timeout if a.timeout > 0 else None).returncode
        except subprocess.TimeoutExpired:
            rc = "timeout"
        except OSError as e:
            log.write(f"cannot run: {e}\n")
            rc = "cannot-run"
    os.replace(logtmp, a.log)
    secs = time.monotonic() - t0
    # without a report row (error, timeout): these two options change the connectivity
    # (flips remove tets, splits add some); --fewest-flips keeps it only when tetbound
    # says it undid every flip. With a row, tetbound's keeps_connectivity column decides.
    changes = any(x in cmd for x in ("--flip-valence3", "--split-boundary-tets"))
    if "--fewest-flips" in cmd:
        changes = not any(" flips undone: the output has the input's connectivity" in l for l in open(a.log))
    row = {"case": a.case, "generator": a.generator, "generator_cmd": gen_cmd,
           "keeps_connectivity": "no" if changes else "yes", "exit_code": rc}
    # tool column: the flags only (drop the binary, subcommand, input, output and picture)
    flags, skip = [], 0
    start = cmd.index("improve") + 2 if "improve" in cmd else 0
    for x in cmd[start:]:
        if skip:
            skip = 0
            continue
        if x in ("-o", "--output", "--plot", "--render"):
            skip = 1
            continue
        flags.append(x)
    row["tool"] = "tetbound " + " ".join(flags)
    have = False
    if os.path.exists(report):
        with open(report, newline="") as f:
            rows = list(csv.DictReader(f))
        os.remove(report)
        if rows:
            row.update(rows[-1])
            # tetbound's own column (true/false) says whether flips or splits were kept
            row["keeps_connectivity"] = "no" if rows[-1].get("keeps_connectivity") == "false" else (
                "yes" if rows[-1].get("keeps_connectivity") == "true" else row["keeps_connectivity"])
            have = True
    if not have:
        last = ""
        with open(a.log) as f:
            for line in f:
                if line.strip():
                    last = line.strip()
        row["mesh"] = a.mesh
        row["status"] = "timeout" if rc == "timeout" else "error"
        row["reason"] = (f"killed after {a.timeout:g} s" if rc == "timeout"
                         else f"exit {rc}: {last}")
        row["seconds"] = f"{secs:.3f}"
    elif rc not in (0, 3):
        row["status"] = f"error ({row.get('status', '')})"
    write_row(a.row, row)
    print(f"{a.case}: {row['status']} (exit {rc}) {row.get('reason', '')}".rstrip())
    return 0


if __name__ == "__main__":
    sys.exit(main())
