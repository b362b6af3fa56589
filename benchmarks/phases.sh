#!/usr/bin/env bash
# Where the time of one large improvement goes (issue 23's phase split): a CGAL Mesh_3
# mesh of libcgal-demo's elephant with about 1M tets (the scale benchmark's
# elephant_cgal_1m, made here unless it exists), improved with the default flags to
# K = 5, RUNS times; each stage's median over the runs. Run from the repository root:
#
#   bash benchmarks/phases.sh
#
# Needs the CGAL mesher (make -C pipelines/cgal) and libcgal-demo. Results:
# benchmarks/results/phases.md. Knobs (environment): RUNS (3), SIZE (0.0042, the
# mesher's --facet-size and --cell-size), SKIP_BUILD (0), NICE ("nice -n 10").
set -euo pipefail
BENCH=phases W=benchmarks/work/phases
source "$(dirname "${BASH_SOURCE[0]}")/preamble.sh"
RUNS=${RUNS:-3}
SIZE=${SIZE:-0.0042}
surface=$W/elephant.off
[[ -f $surface ]] || tar -xzOf /usr/share/doc/libcgal-dev/data.tar.gz data/meshes/elephant.off > "$surface"
mesh=$W/elephant_cgal_$SIZE.mesh
if [[ ! -f $mesh ]]; then
  log "meshing elephant with CGAL Mesh_3 (size $SIZE)"
  "${NICE_CMD[@]}" pipelines/cgal/build/mesh3 "$surface" "$mesh.tmp" --facet-size "$SIZE" --cell-size "$SIZE" --seed 0 >&2
  mv "$mesh.tmp" "$mesh"
fi
for i in $(seq 1 "$RUNS"); do
  log "run $i of $RUNS"
  /usr/bin/time -f "wall %e peak_kib %M" "${NICE_CMD[@]}" "$BIN" improve "$mesh" -o "$W/out.vtk" \
    --report "$W/rows/run$i.csv" > /dev/null 2> "$W/logs/run$i.log"
done
python3 -B - "$W" "$R/phases.md" "$RUNS" "$SIZE" "$(git rev-parse --short HEAD)" <<'PY'
import csv, re, statistics, sys, os, platform, subprocess, datetime
w, out, runs, size, rev = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
stages, walls, peaks, rows = {}, [], [], []
for i in range(1, runs + 1):
    text = open(f"{w}/logs/run{i}.log").read()
    line = [l for l in text.splitlines() if l.startswith("tetbound: time: ")][-1]
    for name, s in re.findall(r"([a-z ]+) ([0-9.]+) s", line[len("tetbound: time: "):]):
        stages.setdefault(name.strip(), []).append(float(s))
    m = re.search(r"wall ([0-9.]+) peak_kib ([0-9]+)", text)
    walls.append(float(m.group(1))); peaks.append(int(m.group(2)) / 1024)
    rows.append(next(csv.DictReader(open(f"{w}/rows/run{i}.csv"))))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
mem = next(l.split()[1] for l in open("/proc/meminfo") if l.startswith("MemTotal"))
wall = statistics.median(walls)
with open(out, "w") as f:
    f.write("# Where the time goes: one ~1M-tet CGAL Mesh_3 mesh, default flags, K = 5\n\n")
    f.write(f"- machine: {os.cpu_count()} cores, {cpu}, {int(mem) / 2**20:.1f} GiB; load average {open('/proc/loadavg').read().split()[:3]}\n")
    f.write(f"- date: {datetime.datetime.utcnow():%Y-%m-%d %H:%M} UTC; git revision {rev}\n")
    f.write(f"- command: `RUNS={runs} SIZE={size} bash benchmarks/phases.sh` (mesh: `mesh3 elephant.off --facet-size {size} --cell-size {size} --seed 0`)\n")
    r = rows[0]
    f.write(f"- mesh: {r['tets']} tets; status {', '.join(x['status'] for x in rows)}; K after {r['k_after']}\n")
    f.write(f"- wall (whole process, median of {runs}): {wall:.2f} s; peak memory {statistics.median(peaks):.0f} MiB\n\n")
    f.write("The stages as `tetbound improve` prints them on its last stderr line (setup = the fast method's fill-reducing\n")
    f.write("orderings and sparse Cholesky factorisation of the Laplacian; iterations = the alternating projection).\n\n")
    f.write("| stage | median s | share of wall |\n|---|---:|---:|\n")
    for name, v in stages.items():
        s = statistics.median(v)
        f.write(f"| {name} | {s:.2f} | {100 * s / wall:.0f}% |\n")
print(open(out).read())
PY
