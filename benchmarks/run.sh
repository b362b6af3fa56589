#!/usr/bin/env bash
# tetbound benchmarks. Run from the repository root:
#
#   bash benchmarks/run.sh [quality|improve|all]      (default: all)
#
# Builds the release binary, generates the input meshes it needs under
# benchmarks/work/ (skipping ones already there), runs the measurements and writes
# benchmarks/results/{quality,improve}.{csv,md}. See benchmarks/README.md.
#
# Knobs (environment): QUALITY_RUNS (5), IMPROVE_RUNS_SMALL (3, the ~20K meshes),
# IMPROVE_RUNS_LARGE (1, the ~100K meshes), LARGE_MAX_ITERATIONS (8, --max-iterations
# of the ~100K runs), IMPROVE_LARGE (1; 0 skips the ~100K runs), NICE ("nice -n 10"; the machine is shared), TETBOUND_THREADS
# (unset = tetbound's default, all cores), SKIP_BUILD (0; 1 uses the existing binary).
set -euo pipefail

MODE=${1:-all}
case "$MODE" in
  quality|improve|all) ;;
  *) echo "usage: bash benchmarks/run.sh [quality|improve|all]" >&2; exit 2 ;;
esac

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"

QUALITY_RUNS=${QUALITY_RUNS:-5}
IMPROVE_RUNS_SMALL=${IMPROVE_RUNS_SMALL:-3}
IMPROVE_RUNS_LARGE=${IMPROVE_RUNS_LARGE:-1}
LARGE_MAX_ITERATIONS=${LARGE_MAX_ITERATIONS:-8}
NICE=${NICE:-nice -n 10}
read -r -a NICE_CMD <<< "$NICE"

B=benchmarks
W=$B/work                 # generated meshes, raw measurements (not committed)
R=$B/results              # committed results
RAW=$W/raw
SURF=$W/surfaces
MESHES=$W/meshes
BIN=$W/build/tetbound     # snapshot of target/release/tetbound, see below
PHASES_BIN=$W/build/quality_phases
MESH3=pipelines/cgal/build/mesh3
CGAL_ARCHIVE=/usr/share/doc/libcgal-dev/data.tar.gz

THREADS_ARGS=()
if [[ -n "${TETBOUND_THREADS:-}" ]]; then THREADS_ARGS=(--threads "$TETBOUND_THREADS"); fi

mkdir -p "$W" "$R" "$RAW" "$SURF" "$MESHES" "$W/build"

log() { echo "[bench $(date +%H:%M:%S)] $*" >&2; }

# ---------------------------------------------------------------- tools
if [[ ! -x /usr/bin/time ]]; then
  log "installing GNU time (/usr/bin/time)"
  if [[ $(id -u) -eq 0 ]]; then apt-get install -y time; else sudo apt-get install -y time; fi
fi
command -v tetgen >/dev/null || { echo "tetgen not found (apt-get install tetgen)" >&2; exit 1; }
command -v python3 >/dev/null || { echo "python3 not found" >&2; exit 1; }
[[ -f $CGAL_ARCHIVE ]] || { echo "$CGAL_ARCHIVE missing (apt-get install libcgal-demo)" >&2; exit 1; }

if [[ ${SKIP_BUILD:-0} == 1 ]]; then
  log "SKIP_BUILD=1: using the existing target/release/tetbound as is"
else
  log "building tetbound (cargo build --release)"
  "${NICE_CMD[@]}" cargo build --release 2>&1 | tail -n 3 >&2
fi
[[ -x target/release/tetbound ]] || { echo "target/release/tetbound missing" >&2; exit 1; }
# Measure a snapshot of the binary, so a rebuild in the tree during the (long) run
# cannot change what is measured half way; its checksum goes into the results.
cp -p target/release/tetbound "$BIN"
REV=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
# -dirty: tracked or untracked changes outside benchmarks/ (what the binary is built from)
if [[ -n $(git --no-optional-locks status --porcelain -- . ':(exclude)benchmarks' 2>/dev/null) ]]; then REV=$REV-dirty; fi
{
  echo "git revision (when built): $REV"
  echo "binary: $BIN = copy of target/release/tetbound built $(date -u -r target/release/tetbound '+%Y-%m-%d %H:%M:%S UTC'), sha256 $(sha256sum "$BIN" | cut -c1-16)"
  echo "version: $("$BIN" --version)"
} > "$RAW/build.txt"

# The generator / conversion commands actually used for each mesh, one per line:
# "id<TAB>command". Rewritten on every run (commands are recorded whether or not the
# mesh had to be regenerated).
GEN=$RAW/generators.tsv
: > "$GEN"

surface() { # NAME -> $SURF/NAME.off, extracted from the CGAL data archive once
  local name=$1
  if [[ ! -s $SURF/$name.off ]]; then
    tar xzf "$CGAL_ARCHIVE" -O "data/meshes/$name.off" > "$SURF/$name.off"
  fi
}

# tetgen_mesh ID SURFACE SWITCHES: $MESHES/ID.1.{node,ele,face} from data/meshes/SURFACE.off
tetgen_mesh() {
  local id=$1 surf=$2 sw=$3
  surface "$surf"
  printf '%s\ttetgen -%s %s.off   # %s.off = data/meshes/%s.off of %s; run in %s\n' \
    "$id" "$sw" "$id" "$id" "$surf" "$CGAL_ARCHIVE" "$MESHES" >> "$GEN"
  if [[ -s $MESHES/$id.1.ele && -s $MESHES/$id.1.node ]]; then return; fi
  log "tetgen -$sw $surf.off -> $MESHES/$id.1.*"
  cp "$SURF/$surf.off" "$MESHES/$id.off"
  (cd "$MESHES" && "${NICE_CMD[@]}" tetgen "-${sw}Q" "$id.off" > "$id.tetgen.log" 2>&1)
}

# cgal_mesh ID SURFACE ARGS...: $MESHES/ID.mesh with CGAL Mesh_3 (pipelines/cgal/mesh3)
cgal_mesh() {
  local id=$1 surf=$2; shift 2
  surface "$surf"
  printf '%s\t%s data/meshes/%s.off %s %s\n' "$id" "$MESH3" "$surf" "$MESHES/$id.mesh" "$*" >> "$GEN"
  if [[ -s $MESHES/$id.mesh ]]; then return; fi
  if [[ ! -x $MESH3 ]]; then log "building $MESH3"; "${NICE_CMD[@]}" make -C pipelines/cgal >&2; fi
  log "mesh3 $surf.off $* -> $MESHES/$id.mesh"
  "${NICE_CMD[@]}" "$MESH3" "$SURF/$surf.off" "$MESHES/$id.mesh" "$@" 2> "$MESHES/$id.mesh3.log"
}

# to_medit ID: $MESHES/ID.mesh from $MESHES/ID.1.ele (tetbound convert)
to_medit() {
  local id=$1
  printf '%s.mesh\t%s convert %s %s\n' "$id" "$BIN" "$MESHES/$id.1.ele" "$MESHES/$id.mesh" >> "$GEN"
  if [[ -s $MESHES/$id.mesh ]]; then return; fi
  "${NICE_CMD[@]}" "$BIN" convert "$MESHES/$id.1.ele" "$MESHES/$id.mesh"
}

# timed OUT_STDOUT OUT_STDERR CMD...: runs CMD under /usr/bin/time -v (niced); sets
# T_WALL (s, from date, ns resolution), T_RSS (KB), T_USER, T_SYS (s), T_RC.
timed() {
  local out=$1 err=$2; shift 2
  local tv; tv=$(mktemp)
  local t0 t1
  t0=$(date +%s%N)
  set +e
  /usr/bin/time -v -o "$tv" "${NICE_CMD[@]}" "$@" > "$out" 2> "$err"
  T_RC=$?
  set -e
  t1=$(date +%s%N)
  T_WALL=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", (b - a) / 1e9 }')
  T_RSS=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$tv")
  T_USER=$(awk -F': ' '/User time \(seconds\)/ { print $2 }' "$tv")
  T_SYS=$(awk -F': ' '/System time \(seconds\)/ { print $2 }' "$tv")
  rm -f "$tv"
}

# ---------------------------------------------------------------- quality
run_quality() {
  local cmds=$RAW/quality.commands
  : > "$cmds"
  cut -d' ' -f1-3 /proc/loadavg > "$RAW/quality.load_start"
  date -u '+%Y-%m-%d %H:%M:%S UTC' > "$RAW/quality.started"
  cp "$RAW/build.txt" "$RAW/quality.build.txt"
  # ~100K and ~1M tets from TetGen on elephant.off (volume constraints chosen by trial,
  # actual counts are in the results). -pq1.2 alone already gives 150K tets on this
  # surface, so the ~100K mesh uses radius-edge 1.4.
  tetgen_mesh elephant_100k elephant pq1.4a8e-6
  tetgen_mesh elephant_1m elephant pq1.2a2.2e-7
  to_medit elephant_100k
  to_medit elephant_1m

  # the library-level phase split (benchmarks/quality_phases.rs, compiled with rustc
  # against the release rlib: no Cargo.toml entry needed)
  local phases_ok=1
  log "compiling $PHASES_BIN"
  local rustc_cmd=(rustc --edition 2021 -C opt-level=3 -o "$PHASES_BIN" "$B/quality_phases.rs"
                   --extern "tetbound=target/release/libtetbound.rlib" -L "dependency=target/release/deps")
  echo "${rustc_cmd[*]}" >> "$cmds"
  if ! "${NICE_CMD[@]}" "${rustc_cmd[@]}" 2> "$RAW/quality_phases.build.log" || ! cmp -s target/release/tetbound "$BIN"; then
    log "quality_phases did not compile (see $RAW/quality_phases.build.log) or the tree was rebuilt meanwhile; skipping the phase split"
    phases_ok=0
  fi

  local runs_csv=$RAW/quality_runs.csv
  echo "mesh,format,file,run,wall_s,rss_kb,user_s,sys_s,rc" > "$runs_csv"
  rm -f "$RAW"/quality_out.*.csv
  local id fmt file
  for id in elephant_100k elephant_1m; do
    for fmt in tetgen medit; do
      if [[ $fmt == tetgen ]]; then file=$MESHES/$id.1.ele; else file=$MESHES/$id.mesh; fi
      local cmd=("$BIN" "${THREADS_ARGS[@]}" quality "$file")
      echo "/usr/bin/time -v $NICE ${cmd[*]} > $RAW/quality_out.$id.$fmt.csv   # 1 warm-up + $QUALITY_RUNS timed runs" >> "$cmds"
      log "quality $file: warm-up + $QUALITY_RUNS runs"
      timed /dev/null /dev/null "${cmd[@]}"   # warm-up: page cache, not recorded
      local r
      for ((r = 1; r <= QUALITY_RUNS; r++)); do
        timed "$RAW/quality_out.$id.$fmt.csv" "$RAW/quality_err.$id.$fmt.txt" "${cmd[@]}"
        [[ $T_RC -eq 0 ]] || log "quality exited with $T_RC (see $RAW/quality_err.$id.$fmt.txt)"
        echo "$id,$fmt,$file,$r,$T_WALL,$T_RSS,$T_USER,$T_SYS,$T_RC" >> "$runs_csv"
      done
    done
  done

  rm -f "$RAW/quality_phases.csv"
  if [[ $phases_ok -eq 1 ]]; then
    local pcmd=("$PHASES_BIN" --runs "$QUALITY_RUNS"
                "$MESHES/elephant_100k.1.ele" "$MESHES/elephant_100k.mesh"
                "$MESHES/elephant_1m.1.ele" "$MESHES/elephant_1m.mesh")
    echo "$NICE ${pcmd[*]} > $RAW/quality_phases.csv" >> "$cmds"
    log "quality phases ($QUALITY_RUNS runs each, in one process)"
    "${NICE_CMD[@]}" "${pcmd[@]}" > "$RAW/quality_phases.csv"
  fi
  cut -d' ' -f1-3 /proc/loadavg > "$RAW/quality.load_end"
  python3 -B "$B/summarize.py" quality "$RAW" "$R"
}

# ---------------------------------------------------------------- improve
# improve_case CASE MESHFILE RUNS K EXTRA_ARGS...: RUNS runs of
#   tetbound improve MESHFILE -o OUT.mesh -K K --log LOG.csv --report ROW.csv -q EXTRA...
improve_case() {
  local case_id=$1 mesh=$2 runs=$3 k=$4; shift 4
  local dir=$W/improve/$case_id
  mkdir -p "$dir"
  local r
  for ((r = 1; r <= runs; r++)); do
    rm -f "$dir/row.$r.csv" "$dir/log.$r.csv" "$dir/out.$r.mesh"
    local cmd=("$BIN" "${THREADS_ARGS[@]}" improve "$mesh" -o "$dir/out.$r.mesh" -K "$k"
               --log "$dir/log.$r.csv" --report "$dir/row.$r.csv" -q "$@")
    [[ $r -eq 1 ]] && echo "$case_id	/usr/bin/time -v $NICE ${cmd[*]}   # x$runs (run r writes out.r.mesh, log.r.csv, row.r.csv)" >> "$RAW/improve.commands"
    log "improve $case_id run $r/$runs: ${cmd[*]}"
    timed "$dir/stdout.$r.txt" "$dir/stderr.$r.txt" "${cmd[@]}"
    log "  -> exit $T_RC, ${T_WALL} s, max RSS ${T_RSS} KB"
    echo "$case_id,$mesh,$r,$T_WALL,$T_RSS,$T_USER,$T_SYS,$T_RC,$dir/log.$r.csv,$dir/row.$r.csv,$k,$*" >> "$RAW/improve_runs.csv"
  done
}

run_improve() {
  : > "$RAW/improve.commands"
  cut -d' ' -f1-3 /proc/loadavg > "$RAW/improve.load_start"
  date -u '+%Y-%m-%d %H:%M:%S UTC' > "$RAW/improve.started"
  cp "$RAW/build.txt" "$RAW/improve.build.txt"
  # ~20K and ~100K tets, one TetGen and one CGAL Mesh_3 mesh of each size, real surfaces
  tetgen_mesh eight_20k eight pq1.2
  cgal_mesh elephant_cgal_20k elephant --facet-size 0.015 --cell-size 0.015 --seed 0
  tetgen_mesh elephant_100k elephant pq1.4a8e-6
  cgal_mesh elephant_cgal_100k elephant --facet-size 0.009 --cell-size 0.009 --seed 0

  echo "case,mesh,run,wall_s,rss_kb,user_s,sys_s,rc,log,row,k,extra" > "$RAW/improve_runs.csv"
  improve_case tetgen_20k_free "$MESHES/eight_20k.1.ele" "$IMPROVE_RUNS_SMALL" 5
  improve_case cgal_20k_free "$MESHES/elephant_cgal_20k.mesh" "$IMPROVE_RUNS_SMALL" 5

  # pinned boundary: ask for K=5 to learn the floor from the error, then floor * 1.05
  local probe=$W/improve/pin_probe.txt
  mkdir -p "$W/improve"
  local pcmd=("$BIN" "${THREADS_ARGS[@]}" improve "$MESHES/elephant_cgal_20k.mesh" -o "$W/improve/pin_probe.mesh" -K 5 --pin-boundary -q)
  echo "cgal_20k_pin_probe	$NICE ${pcmd[*]}   # prints the pinned floor" >> "$RAW/improve.commands"
  set +e
  "${NICE_CMD[@]}" "${pcmd[@]}" > /dev/null 2> "$probe"
  set -e
  local floor
  floor=$(grep -oE 'below the floor [0-9.]+' "$probe" | awk '{ print $4 }' | head -n 1 || true)
  if [[ -n $floor ]]; then
    local kpin
    kpin=$(awk -v f="$floor" 'BEGIN { printf "%.4f", f * 1.05 }')
    echo "$floor" > "$RAW/pin_floor.txt"
    improve_case cgal_20k_pin "$MESHES/elephant_cgal_20k.mesh" "$IMPROVE_RUNS_SMALL" "$kpin" --pin-boundary
  else
    log "no pinned floor in the K=5 --pin-boundary message (see $probe); pinned run skipped"
    rm -f "$RAW/pin_floor.txt"
  fi

  if [[ ${IMPROVE_LARGE:-1} == 0 ]]; then
    log "IMPROVE_LARGE=0: ~100K runs skipped"
    cut -d' ' -f1-3 /proc/loadavg > "$RAW/improve.load_end"
    python3 -B "$B/summarize.py" improve "$RAW" "$R"
    return
  fi
  improve_case tetgen_100k_free "$MESHES/elephant_100k.1.ele" "$IMPROVE_RUNS_LARGE" 5 --max-iterations "$LARGE_MAX_ITERATIONS"
  improve_case cgal_100k_free "$MESHES/elephant_cgal_100k.mesh" "$IMPROVE_RUNS_LARGE" 5 --max-iterations "$LARGE_MAX_ITERATIONS"
  cut -d' ' -f1-3 /proc/loadavg > "$RAW/improve.load_end"
  python3 -B "$B/summarize.py" improve "$RAW" "$R"
}

case "$MODE" in
  quality) run_quality ;;
  improve) run_improve ;;
  all) run_quality; run_improve ;;
esac
log "done: results in $R/"
