#!/usr/bin/env bash
# Keeping the shape on poor surfaces (issue 20): TetGen -pq1.2Y meshes of the pipelines'
# eight surfaces (TetGen keeps the input surface triangulation, 0.0-30 deg min angles),
# improved to K = 5 with
#   free                the boundary may move (the reference time)
#   slide-keep          --boundary slide --keep-connectivity (0.5% of the diagonal)
#   slide               --boundary slide: the default, which tries again with
#                       --split-boundary-tets=over --flip-valence3 when not certified
#   slide+split         ... --split-boundary-tets (an interior vertex for each all-boundary tet)
#   slide+split+flip    ... --split-boundary-tets --flip-valence3
#   slide+split=over    ... --split-boundary-tets=over (only the all-boundary tets over K)
#   slide+split=over+flip
#   slide+refine        --boundary slide --refine-surface (the default second try included)
# Each success is checked by tetbound's own certificate (exact orient3d, K), its exact
# point-triangle deviation to the input surface and its self-intersection test, all in the
# report row. Run from the repository root:
#
#   bash benchmarks/poor_surfaces.sh
#
# Results: benchmarks/results/poor_surfaces.{csv,md}. Knobs (environment): TIMEOUT (300 s
# per run), NICE ("nice -n 10"), SKIP_BUILD (0), SURFACES, CONFIGS (names, default all).
set -euo pipefail

TIMEOUT=${TIMEOUT:-300}
SURFACES=${SURFACES:-hand femur elephant fandisk homer knot1 triceratops eight}
BENCH=poor_surfaces W=benchmarks/work/poor
source "$(dirname "${BASH_SOURCE[0]}")/preamble.sh"

# the meshes, by the pipelines' own generator rule (exact command beside each)
make -C pipelines --no-print-directory B="$ROOT/benchmarks/work/default/pipeline" NICE="$NICE" \
  SURFACES="$SURFACES" TG_VARIANTS=pq12Y CGAL_VARIANTS= meshes >&2
M=benchmarks/work/default/pipeline/meshes

configs=("free|" "slide-keep|--boundary slide --keep-connectivity" "slide|--boundary slide"
  "slide+split|--boundary slide --split-boundary-tets"
  "slide+split+flip|--boundary slide --split-boundary-tets --flip-valence3"
  "slide+split=over|--boundary slide --split-boundary-tets=over"
  "slide+split=over+flip|--boundary slide --split-boundary-tets=over --flip-valence3"
  "slide+refine|--boundary slide --refine-surface")
# CONFIGS (environment) picks some of them by name, e.g. CONFIGS="free slide"
if [[ -n "${CONFIGS:-}" ]]; then
  picked=()
  for c in "${configs[@]}"; do [[ " $CONFIGS " == *" ${c%%|*} "* ]] && picked+=("$c"); done
  configs=("${picked[@]}")
fi
for s in $SURFACES; do
  mesh=$M/${s}__tg-pq12Y.node
  for c in "${configs[@]}"; do
    name=${c%%|*}
    read -r -a flags <<< "${c#*|}"
    improve_row "$s~$name" "$BIN" "$mesh" "${flags[@]}"
  done
done

python3 -B benchmarks/poor_surfaces_summary.py "$W" "$R" "$(git rev-parse --short HEAD)" "$SURFACES" \
  "$(printf '%s\n' "${configs[@]}" | cut -d'|' -f1 | tr '\n' ' ')"
log "wrote $R/poor_surfaces.md"
