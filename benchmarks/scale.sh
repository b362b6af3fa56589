#!/usr/bin/env bash
# Mesh improvement at scale (issue "speed and scale", item 2). Run from the repository root:
#
#   bash benchmarks/scale.sh
#
# Real TetGen and CGAL Mesh_3 meshes of about 10K, 100K and 1M tets are generated here
# (timed), TetGen's own optimiser is timed on each (tetgen -rO9/7; with -r and no -q
# TetGen sets the optimisation level to 0), and tetbound improves each to K = 5
# with the fast method: free boundary, and pinned at 1.05 x the floor that its
# all-boundary tets set (pinning cannot go below it). Algorithm 1 (--method qp) runs on
# the smaller meshes so the fast result's Dist to the input can be compared with it.
# Results: benchmarks/results/scale.{csv,md}.
#
# Knobs (environment): K (5), TIMEOUT (1200 s per run), QP_MAX_TETS (120000: qp runs
# only on meshes up to this size), NICE ("nice -n 10"), SKIP_BUILD (0), THREADS (unset),
# FLIPS (0; 1 adds --flip-valence3 to the fast runs, which TetGen's meshes need to reach
# K = 5: see benchmarks/results/flip.md; it changes the connectivity, so the qp runs,
# which compare Dist on the same mesh, are then skipped, and the results go to
# benchmarks/results/scale_flips.{csv,md}).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
K=${K:-5}
TIMEOUT=${TIMEOUT:-1200}
QP_MAX_TETS=${QP_MAX_TETS:-120000}
NICE=${NICE:-nice -n 10}
read -r -a NICE_CMD <<< "$NICE"
FLIPS=${FLIPS:-0}
NAME=scale
[[ $FLIPS == 1 ]] && NAME=scale_flips
W=benchmarks/work/$NAME
R=benchmarks/results
MESH3=pipelines/cgal/build/mesh3
ARCHIVE=/usr/share/doc/libcgal-dev/data.tar.gz
mkdir -p "$W/meshes" "$W/rows" "$W/logs" "$R"
log() { echo "[scale $(date +%H:%M:%S)] $*" >&2; }

[[ -x /usr/bin/time ]] || { echo "GNU time missing: apt-get install -y time" >&2; exit 1; }
command -v tetgen >/dev/null || { echo "tetgen missing: apt-get install -y tetgen" >&2; exit 1; }
[[ -f $ARCHIVE ]] || { echo "$ARCHIVE missing: apt-get install -y libcgal-demo" >&2; exit 1; }
[[ -x $MESH3 ]] || make -C pipelines/cgal >&2
if [[ "${SKIP_BUILD:-0}" != 1 ]]; then cargo build --release >&2; fi
BIN=$W/tetbound
cp target/release/tetbound "$BIN"
THREADS_ARGS=()
[[ -n "${THREADS:-}" ]] && THREADS_ARGS=(--threads "$THREADS")
FLIP_ARGS=()
if [[ $FLIPS == 1 ]]; then FLIP_ARGS=(--flip-valence3); QP_MAX_TETS=0; fi

# timed NAME CMD...: runs CMD (niced) under GNU time; appends "NAME wall rss rc" to times.tsv
TIMES=$W/times.tsv
: > "$TIMES"
timed() {
  local name=$1; shift
  local t0 t1 rc
  t0=$(date +%s%N)
  set +e
  timeout "$TIMEOUT" /usr/bin/time -f "%M" -o "$W/logs/$name.rss" "${NICE_CMD[@]}" "$@" > "$W/logs/$name.out" 2> "$W/logs/$name.err"
  rc=$?
  set -e
  t1=$(date +%s%N)
  printf '%s\t%s\t%s\t%s\n' "$name" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", (b - a) / 1e9 }')" \
    "$(tail -n 1 "$W/logs/$name.rss" 2>/dev/null || echo)" "$rc" >> "$TIMES"
}

# id, generator, arguments (surface first)
CASES=(
  "hand_cgal_10k|mesh3|hand --odt --facet-size 0.03 --cell-size 0.03 --seed 0"
  "hand_tg_10k|tetgen|hand -pq1.2Y"
  "elephant_cgal_100k|mesh3|elephant --facet-size 0.009 --cell-size 0.009 --seed 0"
  "elephant_tg_100k|tetgen|elephant -pq1.4a8e-6"
  "elephant_tg_1m|tetgen|elephant -pq1.2a2.2e-7"
  "elephant_cgal_1m|mesh3|elephant --facet-size 0.0042 --cell-size 0.0042 --seed 0"
)
: > "$W/generators.tsv"
for c in "${CASES[@]}"; do
  IFS='|' read -r id gen args <<< "$c"
  read -r surface flags <<< "$args"
  tar xzf "$ARCHIVE" -O "data/meshes/$surface.off" > "$W/meshes/$id.off"
  if [[ $gen == mesh3 ]]; then
    log "$id: mesh3 $surface.off $flags"
    printf '%s\tmesh3 %s.off %s.mesh %s\n' "$id" "$surface" "$id" "$flags" >> "$W/generators.tsv"
    # shellcheck disable=SC2086
    timed "$id@generate" "$MESH3" "$W/meshes/$id.off" "$W/meshes/$id.mesh" $flags
    mesh=$W/meshes/$id.mesh
    "$BIN" convert "$mesh" "$W/meshes/$id.1.node" 2> /dev/null   # TetGen's -r reads .node/.ele
  else
    log "$id: tetgen $flags $surface.off"
    printf '%s\ttetgen %s %s.off\n' "$id" "$flags" "$surface" >> "$W/generators.tsv"
    timed "$id@generate" tetgen "${flags}Q" "$W/meshes/$id.off"
    mesh=$W/meshes/$id.1.node
  fi
  log "$id: tetgen -rO9/7"
  rm -rf "$W/meshes/$id.peer" && mkdir -p "$W/meshes/$id.peer"
  cp "$W/meshes/$id.1.node" "$W/meshes/$id.1.ele" "$W/meshes/$id.peer/"
  timed "$id@tetgen-rO" tetgen -rO9/7Q "$W/meshes/$id.peer/$id.1.node"
  log "$id: tetbound free"
  rm -f "$W/rows/$id@fast-free.csv" "$W/rows/$id@fast-pin.csv" "$W/rows/$id@qp-free.csv"
  timed "$id@fast-free" "$BIN" "${THREADS_ARGS[@]}" improve "$mesh" -o "$W/out.vtk" -K "$K" --method fast "${FLIP_ARGS[@]}" -q --report "$W/rows/$id@fast-free.csv"
  floor=$("$BIN" improve "$mesh" -o "$W/out.vtk" -K 1.0001 --boundary pin -q --report "$W/logs/$id.floor.csv" >/dev/null 2>&1 || true
          python3 -c "import csv,sys; print(list(csv.DictReader(open(sys.argv[1])))[-1]['frozen_k'])" "$W/logs/$id.floor.csv")
  kpin=$(python3 -c "import sys; print(max(float(sys.argv[1]) * 1.05, $K))" "$floor")
  log "$id: tetbound pinned at K = $kpin (floor $floor)"
  timed "$id@fast-pin" "$BIN" "${THREADS_ARGS[@]}" improve "$mesh" -o "$W/out.vtk" -K "$kpin" --boundary pin --method fast "${FLIP_ARGS[@]}" -q --report "$W/rows/$id@fast-pin.csv"
  # the size from the pinned run's row (written even when the bound is refused)
  tets=$(python3 -c "import csv,sys; print(list(csv.DictReader(open(sys.argv[1])))[-1]['tets'])" "$W/logs/$id.floor.csv" 2>/dev/null || echo 0)
  if (( tets > 0 && tets <= QP_MAX_TETS )); then
    log "$id: Algorithm 1 (qp) free"
    timed "$id@qp-free" "$BIN" "${THREADS_ARGS[@]}" improve "$mesh" -o "$W/out.vtk" -K "$K" --method qp -q --report "$W/rows/$id@qp-free.csv"
  fi
done

python3 -B benchmarks/scale_summary.py "$W" "$R" "K=$K TIMEOUT=$TIMEOUT QP_MAX_TETS=$QP_MAX_TETS FLIPS=$FLIPS bash benchmarks/scale.sh" "$NAME"
