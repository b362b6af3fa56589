#!/usr/bin/env bash
# Which method should `tetbound improve` run when none is asked for? Algorithm 1 (one QP
# per iteration, `--method qp`) against the fast method (prefactored alternating
# projection with Anderson mixing, then Algorithm 1 on the few tets left over,
# `--method fast`), one run each, same binary, same session, on:
#   - the two bundled CGAL meshes (tests/data/cgal), the README's example among them;
#   - CGAL Mesh_3 --odt (size 0.03) and TetGen -pq1.2Y / -pq1.2 meshes of libcgal-demo
#     surfaces, made by the pipelines' own generator rules (exact commands beside them),
#     TetGen -pq1.2 only where it stays under 30K tets (Algorithm 1 is slow beyond).
# Free boundary at K = 5, and a pinned boundary on the CGAL meshes at 1.05 x the floor
# that their all-boundary tets set (read from tetbound's refusal at K = 5), the input's
# connectivity kept (--keep-connectivity) so that both methods solve the same problem.
# Run from the repository root:
#
#   bash benchmarks/default_method.sh
#
# Results: benchmarks/results/default_method.{csv,md}. Knobs (environment): TIMEOUT
# (150 s per run; a run past it is recorded as a timeout), NICE ("nice -n 10"),
# SKIP_BUILD (0).
set -euo pipefail

TIMEOUT=${TIMEOUT:-150}
BENCH=default_method W=benchmarks/work/default
source "$(dirname "${BASH_SOURCE[0]}")/preamble.sh"

SURFACES="hand femur elephant knot1 eight armadillo dragknob"
make -C pipelines --no-print-directory B="$ROOT/$W/pipeline" NICE="$NICE" SURFACES="$SURFACES" \
  TG_VARIANTS="pq12 pq12Y" CGAL_VARIANTS=odt CGAL_SIZE=0.03 meshes >&2
M=$W/pipeline/meshes

meshes=(tests/data/cgal/hand-odt.mesh tests/data/cgal/femur-default.mesh)
for s in $SURFACES; do meshes+=("$M/${s}__cgal-odt.mesh"); done
tets() { head -1 "$1" | awk '{print $1}'; }
for s in $SURFACES; do
  if (( $(tets "$M/${s}__tg-pq12Y.ele") <= 60000 )); then meshes+=("$M/${s}__tg-pq12Y.node"); fi
  if (( $(tets "$M/${s}__tg-pq12.ele") <= 30000 )); then meshes+=("$M/${s}__tg-pq12.node"); fi
done

# one run: NAME MESH ARGS... -> rows/NAME.csv (tetbound's report row) + logs/NAME.log (exit, wall)
run() {
  local name=$1 mesh=$2; shift 2
  local row=$W/rows/$name.csv
  rm -f "$row"
  log "$name"
  local start rc
  start=$(date +%s.%N)
  set +e
  timeout "$TIMEOUT" "${NICE_CMD[@]}" "$BIN" improve "$mesh" -o "$W/out.vtk" --report "$row" -q "$@" \
    > "$W/logs/$name.log" 2>&1
  rc=$?
  set -e
  awk -v s="$start" -v e="$(date +%s.%N)" -v rc="$rc" 'BEGIN { printf "exit %d, wall %.2f s\n", rc, e - s }' \
    >> "$W/logs/$name.log"
}

names=()
for mesh in "${meshes[@]}"; do
  base=$(basename "$mesh"); base=${base%.*}
  for method in qp fast; do
    run "$base~free~$method" "$mesh" -K 5 --method "$method"; names+=("$base~free~$method")
    if [[ $mesh == *.mesh ]]; then
      # the pinned boundary's floor (its all-boundary tets cannot change), from the refusal
      # at K = 5 with the input's connectivity (the first floor the message names; a second
      # try's, after splits, follows it); both methods then keep that connectivity
      floor=$("$BIN" improve "$mesh" -o "$W/out.vtk" -K 5 --pin-boundary --keep-connectivity -q 2>&1 \
        | grep -o 'below the floor [0-9.]*' | head -n 1 | grep -o '[0-9.]*$' || true)
      k=$(awk -v f="${floor:-4.7619}" 'BEGIN { printf "%.4f", f * 1.05 }')
      run "$base~pin~$method" "$mesh" -K "$k" --pin-boundary --keep-connectivity --method "$method"
      names+=("$base~pin~$method")
    fi
  done
done

python3 -B benchmarks/default_method_summary.py "$W" "$R" "$(git rev-parse --short HEAD)" "${meshes[@]}"
log "wrote $R/default_method.md"
