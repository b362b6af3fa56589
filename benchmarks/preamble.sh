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
