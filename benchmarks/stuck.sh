#!/usr/bin/env bash
# Default flags on TetGen -pq1.2 meshes that the fast method cannot finish with their own
# connectivity (issue 21: "certified, or an honest failure, in at most 2x the time of the
# fastest method"). Per surface, one run each, same session:
#   before   the binary in BEFORE_BIN (optional: a build without the stuck rule), default flags
#   default  this tree's binary, default flags (free boundary, fast method, connectivity kept)
#   flip     this tree's binary with --flip-valence3, the fastest path that certifies them
# The stuck rule (projection/fast, Resisted::stuck) ends a run when a local finish leaves
# regions uncertified that each hold a tet around an interior edge shared by three tets.
# The meshes are made by the pipelines' own generator rule (exact command beside each).
# Run from the repository root:
#
#   bash benchmarks/stuck.sh
#   BEFORE_BIN=path/to/old/tetbound bash benchmarks/stuck.sh
#
# Results: benchmarks/results/stuck.{csv,md}. Knobs (environment): SURFACES, TIMEOUT (300 s
# per run), NICE ("nice -n 10"), SKIP_BUILD (0), BEFORE_BIN.
set -euo pipefail

TIMEOUT=${TIMEOUT:-300}
SURFACES=${SURFACES:-anchor couplingdown blobby knot1 fandisk rotor pinion turbine handle spool helmet}
BENCH=stuck W=benchmarks/work/stuck
source "$(dirname "${BASH_SOURCE[0]}")/preamble.sh"

make -C pipelines --no-print-directory B="$ROOT/benchmarks/work/default/pipeline" NICE="$NICE" \
  SURFACES="$SURFACES" TG_VARIANTS=pq12 CGAL_VARIANTS= meshes >&2
M=benchmarks/work/default/pipeline/meshes

configs=()
if [[ -n "${BEFORE_BIN:-}" ]]; then
  cp "$BEFORE_BIN" "$W/tetbound-before"
  configs+=("before|$W/tetbound-before|")
fi
configs+=("default|$BIN|" "flip|$BIN|--flip-valence3")
for s in $SURFACES; do
  mesh=$M/${s}__tg-pq12.node
  for c in "${configs[@]}"; do
    IFS='|' read -r name bin flags <<< "$c"
    read -r -a flags <<< "$flags"
    improve_row "$s~$name" "$bin" "$mesh" "${flags[@]}"
  done
done

python3 -B benchmarks/stuck_summary.py "$W" "$R" "$(git rev-parse --short HEAD)" "$SURFACES" \
  "$(printf '%s\n' "${configs[@]}" | cut -d'|' -f1 | tr '\n' ' ')" "${BEFORE_BIN:-}"
log "wrote $R/stuck.md"
