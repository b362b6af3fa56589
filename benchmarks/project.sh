#!/usr/bin/env bash
# `tetbound project` (issue 22): the paper's other uses of Algorithm 1, through the CLI.
#   table2   the paper's Table 2 (Section 5.5): the map f(x,y,z) = (x, y + x^2 sin 5 pi x,
#            z + x^2 cos 5 pi x) of Kuhn grids of the unit cube, 384 to 83K tets, K = 5,
#            free boundary, by fast and by Algorithm 1 (qp, up to 8K tets)
#   tangle   untangling (Section 5.1 with hard constraints): CGAL Mesh_3 and TetGen meshes
#            of libcgal-demo surfaces, the boundary moved by a smooth large deformation and
#            the interior by 0.3 x (or 0 x) of it, so that 1-36% of the tets invert;
#            --pin-boundary, K = 5
#   isometric  --isometric 3 on the Table-2 map (Section 4.4: every sigma in [1/3, 3])
#   flatten  2D (Section 5.4): disks of 3000 triangles of libcgal-demo surfaces mapped into
#            the plane by a cotangent harmonic map (flips on poor triangulations), K = 5
#   twist    a 90-degree twist about the long axis with the vertices of both ends pinned to
#            their twisted positions (--pin), the rest twisted too, or left untwisted
# Every output is checked by benchmarks/check_map.py (no tetbound code: exact orient3d in
# rationals, K by numpy's SVD, pins and held boundary compared bit for bit); its verdict is
# the `check` column. Run from the repository root:
#
#   bash benchmarks/project.sh
#
# Results: benchmarks/results/project.{csv,md}. Knobs: TIMEOUT (600 s per run), NICE,
# SKIP_BUILD, QP_MAX_N (11: Algorithm 1 on the Table-2 grids up to 11^3 cells).
set -euo pipefail

TIMEOUT=${TIMEOUT:-600}
QP_MAX_N=${QP_MAX_N:-11}
BENCH=project W=benchmarks/work/project
source "$(dirname "${BASH_SOURCE[0]}")/preamble.sh"
# the revision the binary snapshot was built from (edits during the run do not change it)
echo "$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src Cargo.toml || echo -dirty)" > "$W/revision"
rm -f "$W"/rows/*.csv "$W"/logs/*.log
PY=$(for p in python3 /usr/bin/python3; do $p -c 'import numpy' 2>/dev/null && { echo $p; break; }; done)
[[ -n "$PY" ]] || { echo "numpy missing: apt-get install -y python3-numpy" >&2; exit 1; }
MAPS="python3 pipelines/tools/maps.py"
make -C pipelines/cgal --no-print-directory >&2
MESH3=pipelines/cgal/build/mesh3
M=$W/meshes
mkdir -p "$M"

# one run: NAME REST MAPPED CHECK_ARGS -- tetbound project flags
run() {
  local name=$1 rest=$2 mapped=$3 check=$4; shift 4
  local out=$W/out/$name.mesh
  mkdir -p "$W/out"; rm -f "$out"
  log "$name: project $* "
  local t0 rc=0; t0=$(date +%s.%N)
  timeout "$TIMEOUT" "${NICE_CMD[@]}" "$BIN" project "$rest" "$mapped" -o "$out" -q --report "$W/rows/$name.csv" "$@" \
    2> "$W/logs/$name.log" || rc=$?
  echo "exit $rc, wall $(echo "$(date +%s.%N) - $t0" | bc) s" >> "$W/logs/$name.log"
  local verdict="no output"
  if [[ -f $out ]]; then
    # shellcheck disable=SC2086
    verdict=$("$PY" benchmarks/check_map.py "$rest" "$mapped" "$out" $check || true)
  fi
  echo "$verdict" > "$W/rows/$name.check"
  log "$name: exit $rc; $verdict"
}

# ---- table2
for n in 4 7 9 11 15 19 24; do
  [[ -f $M/cube$n.mapped.mesh ]] || $MAPS table2 "$n" "$M/cube$n" >&2
  for method in fast qp; do
    [[ $method == qp && $n -gt $QP_MAX_N ]] && continue
    run "table2-n$n-$method" "$M/cube$n.rest.mesh" "$M/cube$n.mapped.mesh" "5" --method "$method" --allow-self-intersection
  done
done

# ---- isometric S = 3 on the Table-2 map (Section 4.4)
for n in 4 11 24; do
  run "isometric-n$n-fast" "$M/cube$n.rest.mesh" "$M/cube$n.mapped.mesh" "9 --isometric 3" --isometric 3 --allow-self-intersection
done
for n in 4 7 9; do
  run "isometric-n$n-qp" "$M/cube$n.rest.mesh" "$M/cube$n.mapped.mesh" "9 --isometric 3" --isometric 3 --method qp --allow-self-intersection
done

# ---- meshes of libcgal-demo surfaces (armadillo and dragknob are not in the pipelines)
surface() { [[ -f $M/$1.off ]] || tar -xzOf /usr/share/doc/libcgal-dev/data.tar.gz "data/meshes/$1.off" > "$M/$1.off"; }
for spec in elephant:0.03 knot1:0.03 femur:0.03 armadillo:0.03 dragknob:0.03 elephant:0.015; do
  s=${spec%%:*} size=${spec##*:}
  surface "$s"
  name=cgal-$s-$size
  [[ -f $M/$name.mesh ]] || "$MESH3" "$M/$s.off" "$M/$name.mesh" --facet-size "$size" --cell-size "$size" --seed 0 > "$M/$name.log" 2>&1
done
for s in dragknob knot1; do
  surface "$s"
  if [[ ! -f $M/tetgen-$s.mesh ]]; then
    (cd "$M" && tetgen -pq1.2 -Q "$s.off" > /dev/null && "$ROOT/$BIN" convert "$s.1" "tetgen-$s.mesh" 2>/dev/null && rm -f "$s".1.*)
  fi
done

# ---- tangle
for base in cgal-elephant-0.03 cgal-knot1-0.03 cgal-femur-0.03 cgal-armadillo-0.03 cgal-dragknob-0.03 tetgen-dragknob tetgen-knot1 cgal-elephant-0.015; do
  for kind in "mild|--amplitude 0.08 --interior 0.3" "hard|--amplitude 0.15 --interior 0"; do
    tag=${kind%%|*} flags=${kind#*|}
    p=$M/tangle-$tag-$base
    # shellcheck disable=SC2086
    [[ -f $p.mapped.mesh ]] || $MAPS tangle "$M/$base.mesh" "$p" $flags >&2
    run "tangle-$tag-$base-fast" "$p.rest.mesh" "$p.mapped.mesh" "5 --pin-boundary" --pin-boundary
  done
done
# the Section 5.1 timing point (20K tets) by Algorithm 1 too
p=$M/tangle-mild-cgal-elephant-0.015
run "tangle-mild-cgal-elephant-0.015-qp" "$p.rest.mesh" "$p.mapped.mesh" "5 --pin-boundary" --pin-boundary --method qp

# ---- twist
for base in cgal-femur-0.03 cgal-elephant-0.03 cgal-armadillo-0.03 cgal-knot1-0.03; do
  for interior in twist rest; do
    p=$M/twist-$interior-$base
    [[ -f $p.mapped.mesh ]] || $MAPS twist "$M/$base.mesh" "$p" --angle 90 --interior "$interior" >&2
    run "twist-$interior-$base" "$p.rest.mesh" "$p.mapped.mesh" "5 --pins $p.pins.csv" --pin "$p.pins.csv"
  done
done

# ---- 2D: disks of libcgal-demo surfaces flattened by a cotangent harmonic map (flips
# where the surface triangulation is poor), projected to K = 5 with a free boundary
for spec in femur:0 femur:500 hand:500 homer:0 homer:500 triceratops:0 triceratops:500 elephant:0 knot1:0 bunny00:0; do
  s=${spec%%:*} seed=${spec##*:}
  surface "$s"
  p=$M/flatten-$s-$seed
  [[ -f $p.mapped.obj ]] || "$PY" pipelines/tools/maps.py flatten "$M/$s.off" "$p" --triangles 3000 --seed "$seed" >&2
  out=$W/out/flatten-$s-$seed.obj
  mkdir -p "$W/out"; rm -f "$out" "$W/out/flatten-$s-$seed.best.obj"
  name=flatten-$s-$seed
  log "$name"
  t0=$(date +%s.%N); rc=0
  timeout "$TIMEOUT" "${NICE_CMD[@]}" "$BIN" project "$p.rest.obj" "$p.mapped.obj" -o "$out" -q --report "$W/rows/$name.csv" \
    --best "$W/out/$name.best.obj" 2> "$W/logs/$name.log" || rc=$?
  echo "exit $rc, wall $(echo "$(date +%s.%N) - $t0" | bc) s" >> "$W/logs/$name.log"
  if [[ -f $out ]]; then verdict=$("$PY" benchmarks/check_map.py "$p.rest.obj" "$p.mapped.obj" "$out" 5 || true)
  else
    k=$(grep -o 'lowest bound reached with these constraints is [0-9.]*' "$W/logs/$name.log" | awk '{print $NF}')
    verdict="no output"
    if [[ -n $k ]]; then verdict="no output; best at K $k: $("$PY" benchmarks/check_map.py "$p.rest.obj" "$p.mapped.obj" "$W/out/$name.best.obj" "$(echo "$k * 1.0001" | bc -l)" || true)"; fi
  fi
  echo "$verdict" > "$W/rows/$name.check"
  log "$name: exit $rc; $verdict"
done

python3 benchmarks/project_summary.py "$W" "$R/project"
log "wrote $R/project.csv and $R/project.md"
