#!/usr/bin/env bash
# The K-versus-deviation trade-off of the sliding boundary. Run from the repository root:
#
#   bash benchmarks/slide.sh
#
# Meshes (made by the pipelines' own generator rules, so each has its exact command
# line next to it): CGAL Mesh_3 (ODT + perturb + exude) of elephant, hand, femur, knot1
# and TetGen -pq1.2Y of the pipelines' eight surfaces (poor surface triangulations but
# for elephant, fandisk and knot1). Each is improved to K = 5 (the fast
# method) with a free boundary, a pinned one (at K = 5, and at 1.05 x the floor that its
# all-boundary tets set), and a sliding one within 0.2%, 0.5% and 2% of the diagonal
# (and 0.5% with sharp-feature detection off, --feature-angle 180). Results: benchmarks/results/slide.{csv,md}.
#
# Knobs (environment): K (5), DEVIATIONS ("0.002 0.005 0.02"), MAX_ITERATIONS (1500),
# TIMEOUT (600 s per run), TG_SURFACES, NICE ("nice -n 10"), SKIP_BUILD (0).
set -euo pipefail

K=${K:-5}
DEVIATIONS=${DEVIATIONS:-0.002 0.005 0.02}
MAX_ITERATIONS=${MAX_ITERATIONS:-1500}
TIMEOUT=${TIMEOUT:-600}
BENCH=slide W=benchmarks/work/slide
source "$(dirname "${BASH_SOURCE[0]}")/preamble.sh"

CGAL_SURFACES="elephant hand femur knot1"
TG_SURFACES=${TG_SURFACES:-hand femur elephant fandisk homer knot1 triceratops eight}
log "meshes (pipelines/Makefile rules, B=$W/pipeline)"
make -C pipelines --no-print-directory B="$ROOT/$W/pipeline" NICE="$NICE" \
  SURFACES="$CGAL_SURFACES" TG_VARIANTS= CGAL_VARIANTS=odt meshes >&2
make -C pipelines --no-print-directory B="$ROOT/$W/pipeline" NICE="$NICE" \
  SURFACES="$TG_SURFACES" TG_VARIANTS=pq12Y CGAL_VARIANTS= meshes >&2

cases=()
for s in $CGAL_SURFACES; do cases+=("$s __cgal-odt mesh"); done
for s in $TG_SURFACES; do cases+=("$s __tg-pq12Y node"); done

# one run: NAME MESH ARGS... -> rows/NAME.csv (tetbound's own Table-1 row); K from $RUN_K
run() {
  local name=$1 mesh=$2; shift 2
  local k=${RUN_K:-$K}
  local row=$W/rows/$name.csv
  rm -f "$row" "$W/logs/$name.iterations.csv"
  log "$name"
  local start=$(date +%s.%N)
  set +e
  timeout "$TIMEOUT" "${NICE_CMD[@]}" "$BIN" improve "$mesh" -o "$W/out.vtk" -K "$k" --method fast \
    --max-iterations "$MAX_ITERATIONS" --report "$row" --log "$W/logs/$name.iterations.csv" "$@" > "$W/logs/$name.log" 2>&1
  local rc=$?
  set -e
  awk -v s="$start" -v e="$(date +%s.%N)" -v rc="$rc" 'BEGIN { printf "exit %d, wall %.1f s\n", rc, e - s }' >> "$W/logs/$name.log"
  [[ -f "$row" ]] || echo "(no row: exit $rc)" >&2
}

for c in "${cases[@]}"; do
  read -r surface variant ext <<< "$c"
  mesh=$W/pipeline/meshes/$surface$variant.$ext
  id=$surface$variant
  if [[ ! -f "$mesh" ]]; then log "missing $mesh (generator failed: see its .cmd)"; continue; fi
  run "$id@free" "$mesh" --boundary free
  run "$id@pin" "$mesh" --boundary pin
  # pinned, 5% above the floor its all-boundary tets set (the paper: pinning raises K)
  floor=$(python3 -c "import csv,sys; print(list(csv.DictReader(open(sys.argv[1])))[-1]['frozen_k'])" "$W/rows/$id@pin.csv")
  RUN_K=$(python3 -c "import sys; print(max(float(sys.argv[1]) * 1.05, $K))" "$floor") run "$id@pin-floor" "$mesh" --boundary pin
  for d in $DEVIATIONS; do
    run "$id@slide-$d" "$mesh" --boundary slide --max-deviation "$d"
  done
  # no sharp features at all (only region/marker changes): for smooth organic surfaces
  run "$id@slide-0.005-smooth" "$mesh" --boundary slide --max-deviation 0.005 --feature-angle 180
done

python3 -B benchmarks/slide_summary.py "$W" "$R" "K=$K DEVIATIONS=\"$DEVIATIONS\" MAX_ITERATIONS=$MAX_ITERATIONS TIMEOUT=$TIMEOUT bash benchmarks/slide.sh"
