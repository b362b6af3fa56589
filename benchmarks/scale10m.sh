#!/usr/bin/env bash
# Issue 23's 10M-tet target: a TetGen mesh of libcgal-demo's elephant with about 10M tets
# (`tetgen -pq1.2a1.1e-8`, made here unless it exists), improved to K = 5 with the fast
# method and `--flip-valence3` (what TetGen meshes of this kind need to reach K = 5;
# see flip.md), once, with the phase split, peak memory and wall time. Run from the
# repository root:
#
#   bash benchmarks/scale10m.sh
#
# Needs tetgen and libcgal-demo, about 20 GiB of free memory and 2 GB of disk under
# benchmarks/work/10m. Results: benchmarks/results/scale10m.md. Knobs (environment):
# AREA (1.1e-8, TetGen's -a volume bound), TIMEOUT (3600 s), SKIP_BUILD (0), NICE.
set -euo pipefail
BENCH=scale10m W=benchmarks/work/10m
source "$(dirname "${BASH_SOURCE[0]}")/preamble.sh"
AREA=${AREA:-1.1e-8}
TIMEOUT=${TIMEOUT:-3600}
surface=$W/elephant.off
[[ -f $surface ]] || tar -xzOf /usr/share/doc/libcgal-dev/data.tar.gz data/meshes/elephant.off > "$surface"
mesh=$W/elephant.1
if [[ ! -f $mesh.ele ]]; then
  log "meshing elephant with tetgen -pq1.2a$AREA"
  /usr/bin/time -f "wall %e peak_kib %M" "${NICE_CMD[@]}" tetgen -pq1.2a"$AREA" "$surface" > "$W/logs/tetgen.log" 2> "$W/logs/tetgen.time"
fi
log "improving $(head -1 "$mesh.ele" | cut -d' ' -f1) tets"
set +e
/usr/bin/time -f "wall %e peak_kib %M" timeout "$TIMEOUT" "${NICE_CMD[@]}" "$BIN" improve "$mesh" -o "$W/out.vtk" \
  --flip-valence3 --report "$W/rows/run.csv" > /dev/null 2> "$W/logs/run.log"
rc=$?
set -e
python3 -B - "$W" "$R/scale10m.md" "$AREA" "$rc" "$(git rev-parse --short HEAD)" <<'PY'
import csv, re, sys, os, datetime
w, out, area, rc, rev = sys.argv[1:6]
text = open(f"{w}/logs/run.log").read()
m = re.findall(r"wall ([0-9.]+) peak_kib ([0-9]+)", text)
wall, peak = (float(m[-1][0]), int(m[-1][1]) / 2**20) if m else (float("nan"), float("nan"))
times = [l for l in text.splitlines() if l.startswith("tetbound: time: ")]
rows = list(csv.DictReader(open(f"{w}/rows/run.csv"))) if os.path.exists(f"{w}/rows/run.csv") else []
gen = open(f"{w}/logs/tetgen.time").read() if os.path.exists(f"{w}/logs/tetgen.time") else ""
g = re.findall(r"wall ([0-9.]+) peak_kib ([0-9]+)", gen)
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
mem = next(l.split()[1] for l in open("/proc/meminfo") if l.startswith("MemTotal"))
with open(out, "w") as f:
    f.write("# 10M tets on this machine: TetGen elephant, K = 5, fast method, --flip-valence3\n\n")
    f.write(f"- machine: {os.cpu_count()} cores, {cpu}, {int(mem) / 2**20:.1f} GiB\n")
    f.write(f"- date: {datetime.datetime.utcnow():%Y-%m-%d %H:%M} UTC; git revision {rev}\n")
    f.write(f"- command: `bash benchmarks/scale10m.sh` (mesh: `tetgen -pq1.2a{area} elephant.off`")
    f.write(f"{'; ' + g[-1][0] + ' s, peak ' + str(int(g[-1][1]) // 1024) + ' MiB' if g else ''})\n")
    f.write(f"- exit code {rc}; wall {wall:.1f} s (whole process); peak memory {peak:.2f} GiB\n")
    if rows:
        r = rows[0]
        f.write(f"- tets {r.get('tets')}; status {r.get('status')}; K {r.get('k_before')} -> {r.get('k_after')}; iterations {r.get('iterations')}\n")
    f.write("\nThe stages as `tetbound improve` prints them on its last stderr line:\n\n")
    if times:
        f.write("| stage | s | share of wall |\n|---|---:|---:|\n")
        for name, s in re.findall(r"([a-z ]+) ([0-9.]+) s", times[-1][len("tetbound: time: "):]):
            f.write(f"| {name.strip()} | {float(s):.2f} | {100 * float(s) / wall:.0f}% |\n")
    f.write("\nThe run's summary lines:\n\n```\n")
    for l in text.splitlines():
        if l.startswith("tetbound: ") and "still working" not in l and not l.startswith("tetbound: time: "):
            f.write(l + "\n")
    f.write("```\n")
print(open(out).read())
PY
