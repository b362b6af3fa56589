"""What the benchmark summarisers share: the machine line, one run's report row, exit code
and wall time as the scripts leave them (WORK/rows/NAME.csv, WORK/logs/NAME.log ending with
`exit RC, wall S s`), and the results files' CSV with its header and markdown tables."""
import csv
import os
import time


def machine():
    cpu = "?"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    kb = int(next(l for l in open("/proc/meminfo") if l.startswith("MemTotal")).split()[1])
    load = " ".join(open("/proc/loadavg").read().split()[:3])
    return f"{os.cpu_count()} cores, {cpu}, {kb / 2**20:.1f} GiB; load average at the end {load}"


def run(work, name):
    """(report row or None, exit code, wall seconds) of one run."""
    path = os.path.join(work, "rows", name + ".csv")
    row = None
    if os.path.exists(path):
        rows = list(csv.DictReader(l for l in open(path) if not l.startswith("#")))
        row = rows[-1] if rows else None
    tail = open(os.path.join(work, "logs", name + ".log")).read().strip().splitlines()[-1]
    rc, wall = tail.replace("exit ", "").replace(" s", "").split(", wall ")
    return row, int(rc), float(wall)


def write_md_table(f, head, rows):
    """A markdown table: the header, its rule, one line per row ('|' in a cell becomes '/')."""
    f.write("| " + " | ".join(head) + " |\n|" + "---|" * len(head) + "\n")
    for r in rows:
        f.write("| " + " | ".join(str(x).replace("|", "/") for x in r) + " |\n")


def stamp():
    """The results files' date: now, in UTC."""
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())


def write_csv(path, date, rev, command, head, rows):
    """A results CSV: machine, date, revision and command as '#' lines, then the table."""
    with open(path, "w", newline="") as f:
        f.write(f"# machine: {machine()}\n# date: {date}; git revision {rev}\n# command: {command}\n")
        csv.writer(f).writerows([head] + rows)
