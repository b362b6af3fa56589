#!/usr/bin/env bash
# Repeats the free-boundary fast runs of benchmarks/scale.sh (same meshes, same binary
# snapshot) RUNS times each and writes the medians: benchmarks/results/scale_repeat.{csv,md}.
# Run after bash benchmarks/scale.sh, ideally on an otherwise idle machine:
#
#   RUNS=3 bash benchmarks/scale_repeat.sh [CASE...]     (default: the 10K and 100K cases)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
W=benchmarks/work/scale
RUNS=${RUNS:-3}
CASES=("$@")
[[ ${#CASES[@]} -gt 0 ]] || CASES=(hand_cgal_10k hand_tg_10k elephant_cgal_100k elephant_tg_100k)
[[ -x $W/tetbound ]] || { echo "run bash benchmarks/scale.sh first" >&2; exit 1; }
csv=benchmarks/results/scale_repeat.csv
{
  echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# date: $(date -u '+%Y-%m-%d %H:%M UTC'); git $(git rev-parse --short HEAD); binary $W/tetbound (sha256 $(sha256sum $W/tetbound | cut -c1-16))"
  echo "# command: RUNS=$RUNS bash benchmarks/scale_repeat.sh ${CASES[*]}"
  echo "case,tets,status,runs_s,median_s"
} > "$csv.tmp"
for c in "${CASES[@]}"; do
  mesh=$W/meshes/$c.mesh; [[ -f $mesh ]] || mesh=$W/meshes/$c.1.node
  times=()
  status=
  for _ in $(seq "$RUNS"); do
    rm -f "$W/repeat.csv"
    /usr/bin/time -f "%e" -o "$W/repeat.time" "$W/tetbound" improve "$mesh" -o "$W/repeat.vtk" --method fast -q --report "$W/repeat.csv" >/dev/null 2>&1 || true
    times+=("$(cat "$W/repeat.time" | tail -n 1)")
    status=$(python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1])))[-1]; print(r['status'], r['tets'])" "$W/repeat.csv")
  done
  median=$(printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}')
  read -r st tets <<< "$status"
  echo "$c,$tets,$st,${times[*]},$median" >> "$csv.tmp"
  tail -n 1 "$csv.tmp" >&2
done
mv "$csv.tmp" "$csv"
{
  echo "# Fast method, free boundary, K = 5: repeated runs"
  echo
  grep '^# ' "$csv" | sed 's/^# /- /'
  echo
  echo "| case | tets | status | runs (s) | median (s) |"
  echo "|---|---:|---|---|---:|"
  grep -v '^#' "$csv" | tail -n +2 | awk -F, '{printf "| %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5}'
} > benchmarks/results/scale_repeat.md
cat benchmarks/results/scale_repeat.md
