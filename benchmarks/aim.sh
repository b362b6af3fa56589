#!/usr/bin/env bash
# How close the fast method ends to the input, against its --aim, on the scale benchmark's
# 10K and 100K meshes (issue "speed and scale": default result within 1.25 x the Dist of
# Algorithm 1). Run from the repository root, after benchmarks/scale.sh made the meshes:
#
#   bash benchmarks/aim.sh
#
# Each mesh is improved to K = 5 (free boundary, fast method) at AIMS, RUNS times each;
# Dist to the input comes from tetbound's --report, wall time from the clock (median of
# RUNS). Algorithm 1's Dist is read from benchmarks/results/scale.csv (its qp_dist column:
# Algorithm 1 there is the same code as now). Results: benchmarks/results/aim.{csv,md}.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
AIMS=${AIMS:-"0.95 0.97 0.98 0.99"}
RUNS=${RUNS:-3}
M=benchmarks/work/scale/meshes
W=benchmarks/work/aim
mkdir -p "$W"
cargo build --release >&2
cp target/release/tetbound "$W/tetbound"
: > "$W/runs.tsv"
for id in hand_cgal_10k hand_tg_10k elephant_cgal_100k; do
  mesh=$M/$id.mesh
  [[ -f $mesh ]] || mesh=$M/$id.1.node
  [[ -f $mesh ]] || { echo "$M/$id missing: run bash benchmarks/scale.sh first" >&2; exit 1; }
  for aim in $AIMS; do
    for run in $(seq "$RUNS"); do
      rm -f "$W/row.csv"
      t0=$(date +%s%N)
      "$W/tetbound" improve "$mesh" -o "$W/out.vtk" -K 5 --method fast --aim "$aim" --report "$W/row.csv" -q
      t1=$(date +%s%N)
      dist=$(python3 -c "import csv; print(list(csv.DictReader(open('$W/row.csv')))[-1]['dist_to_input'])")
      printf '%s\t%s\t%s\t%s\t%s\n' "$id" "$aim" "$run" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", (b - a) / 1e9 }')" "$dist" >> "$W/runs.tsv"
    done
  done
done
python3 benchmarks/aim_summary.py "$W/runs.tsv" benchmarks/results/scale.csv benchmarks/results/aim.csv benchmarks/results/aim.md \
  "bash benchmarks/aim.sh (AIMS=\"$AIMS\" RUNS=$RUNS)"
