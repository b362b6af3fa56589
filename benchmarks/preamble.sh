# Sourced by the benchmark scripts, after they set BENCH (their name) and W (their work
# folder under benchmarks/work). Moves to the repository root and sets:
#   NICE_CMD  the words of NICE (default "nice -n 10"), to put before each timed command
#   R         benchmarks/results
#   log MSG   a timestamped line on stderr
#   BIN       a snapshot of target/release/tetbound in $W (built first unless SKIP_BUILD=1),
#             so that a rebuild during the run changes nothing
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
NICE=${NICE:-nice -n 10}
read -r -a NICE_CMD <<< "$NICE"
R=benchmarks/results
mkdir -p "$W/rows" "$W/logs" "$R"
log() { echo "[$BENCH $(date +%H:%M:%S)] $*" >&2; }
if [[ "${SKIP_BUILD:-0}" != 1 ]]; then cargo build --release; fi
BIN=$W/tetbound
cp target/release/tetbound "$BIN"
# improve_row ID TETBOUND MESH FLAGS...: one `improve MESH -K 5` run under TIMEOUT and NICE,
# its report row in $W/rows/ID.csv, its stderr in $W/logs/ID.log followed by a last line
# "exit RC, wall S s" (what bench_common.py's run() reads)
improve_row() {
  local id=$1 bin=$2 mesh=$3 start rc
  shift 3
  rm -f "$W/rows/$id.csv"
  log "$id"
  start=$(date +%s.%N)
  set +e
  timeout "$TIMEOUT" "${NICE_CMD[@]}" "$bin" improve "$mesh" -o "$W/out.vtk" -K 5 -q \
    --report "$W/rows/$id.csv" "$@" > "$W/logs/$id.log" 2>&1
  rc=$?
  set -e
  awk -v s="$start" -v e="$(date +%s.%N)" -v rc="$rc" 'BEGIN { printf "exit %d, wall %.2f s\n", rc, e - s }' \
    >> "$W/logs/$id.log"
}
