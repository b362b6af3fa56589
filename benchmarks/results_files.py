"""What every benchmarks/results file starts with, and atomic writes of CSV and Markdown.

Shared by the *_summary.py scripts. Standard library only.
"""

import csv
import datetime
import os
from pathlib import Path

from summarize import git_revision, machine


def head_lines(command):
    """Machine, load, date, git revision and the exact command, one line each."""
    m = machine()
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return [f"machine: {m['nproc']} cores, {m['cpu']}, {m['memory']}; load average {m['load']}",
            f"date: {date}; git revision {git_revision()}",
            f"command: {command}"]


def write_csv(path: Path, head, cols, rows):
    """`head` as '# ' comment lines, then the header row and `rows` (dicts; None -> empty)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}")
    with open(tmp, "w", newline="") as f:
        for h in head:
            f.write(f"# {h}\n")
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in cols})
    os.replace(tmp, path)


def markdown_table(cols, rows):
    """A Markdown table of `rows` (dicts) over `cols`, as lines; None -> empty cell."""
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join("" if r.get(c) is None else str(r.get(c)) for c in cols) + " |" for r in rows]
    return lines


def write_lines(path: Path, lines):
    """The lines, newline-terminated, written under a temporary name and renamed."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, path)
