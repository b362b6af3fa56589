#!/usr/bin/env bash
# 3-2 flips of interior valence-3 edges (tetbound improve --flip-valence3, and
# --fewest-flips, which undoes all the flips it can once the flipped mesh is certified) on
# the TetGen meshes that the fast method alone leaves over K = 5 (free boundary). Run from
# the repository root:
#
#   bash benchmarks/flip.sh
#
# Each mesh is made here by Debian's tetgen from a libcgal-demo surface, then improved
# to K = 5 up to three times: without flips (capped at NOFLIP_ITERATIONS fast iterations,
# since it does not converge; not on the 1M mesh), with --flip-valence3 and with
# --fewest-flips. Every row comes from tetbound's own --report; wall time and peak RSS
# from GNU time. Results: benchmarks/results/flip.{csv,md}. All cases take about 20
# minutes, 8 of them the 1M mesh's --fewest-flips.
#
# Knobs (environment): K (5), TIMEOUT (1800 s per run), NOFLIP_ITERATIONS (300),
# CASES (space-separated ids below; default all), NICE ("nice -n 10").
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
K=${K:-5}
TIMEOUT=${TIMEOUT:-1800}
NOFLIP_ITERATIONS=${NOFLIP_ITERATIONS:-300}
NICE=${NICE:-nice -n 10}
read -r -a NICE_CMD <<< "$NICE"
W=benchmarks/work/flip
R=benchmarks/results
ARCHIVE=/usr/share/doc/libcgal-dev/data.tar.gz
[[ -x /usr/bin/time ]] || { echo "GNU time missing: apt-get install -y time" >&2; exit 1; }
command -v tetgen >/dev/null || { echo "tetgen missing: apt-get install -y tetgen" >&2; exit 1; }
[[ -f $ARCHIVE ]] || { echo "$ARCHIVE missing: apt-get install -y libcgal-demo" >&2; exit 1; }
cargo build --release >&2
mkdir -p "$W" "$R"
BIN=$W/tetbound
cp target/release/tetbound "$BIN"

# id|surface|tetgen switches|run without flips (1) or not (0: 300 fast iterations at 1M
# tets, to show what the flips are for, add minutes and show nothing new)
ALL=(
  "hand_pq12Y|hand|-pq1.2Y|1"
  "elephant_pq12Y|elephant|-pq1.2Y|1"
  "fandisk_pq12Y|fandisk|-pq1.2Y|1"
  "femur_pq12Y|femur|-pq1.2Y|1"
  "elephant_96k|elephant|-pq1.4a8e-6|1"
  "elephant_1m|elephant|-pq1.2a2.2e-7|0"
)
want=${CASES:-all}
times=$W/times.tsv
: > "$times"
for c in "${ALL[@]}"; do
  IFS='|' read -r id surface switches noflip <<< "$c"
  [[ $want == all || " $want " == *" $id "* ]] || continue
  tar xzf "$ARCHIVE" -O "data/meshes/$surface.off" > "$W/$id.off"
  t0=$(date +%s%N)
  tetgen -Q "$switches" "$W/$id.off" > /dev/null
  t1=$(date +%s%N)
  gen=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", (b - a) / 1e9 }')
  variants=("flips|--flip-valence3" "fewest|--fewest-flips")
  [[ $noflip == 1 ]] && variants=("noflip|--max-iterations $NOFLIP_ITERATIONS" "${variants[@]}")
  for v in "${variants[@]}"; do
    IFS='|' read -r name extra <<< "$v"
    echo "[flip $(date +%H:%M:%S)] $id ($switches) $name" >&2
    report=$W/$id.$name.csv
    rm -f "$report"
    set +e
    # shellcheck disable=SC2086
    timeout "$TIMEOUT" /usr/bin/time -f "%e %M" -o "$W/$id.$name.time" "${NICE_CMD[@]}" "$BIN" improve "$W/$id.1" \
      -o "$W/$id.$name.vtk" -K "$K" --method fast $extra --report "$report" > "$W/$id.$name.out" 2> "$W/$id.$name.err"
    rc=$?
    set -e
    read -r wall rss < <(tail -n 1 "$W/$id.$name.time" 2>/dev/null || echo " ")
    flips=$(grep -o '^tetbound: [0-9]* 3-2 flips of the [0-9]*' "$W/$id.$name.err" | awk '{print $2 "/" $7}' || true)
    kept=$(grep -o -E '^tetbound: (all [0-9]+ flips undone|[0-9]+ of [0-9]+ flips undone; [0-9]+ kept)' "$W/$id.$name.err" \
      | awk '{print ($2 == "all") ? 0 : $(NF - 1)}' || true)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$id" "tetgen $switches $surface.off" "$gen" "$name" "$rc" "$wall" "$rss" "${flips:-}" "${kept:-}" >> "$times"
  done
done
python3 benchmarks/flip_summary.py "$times" "$W" "$R/flip.csv" "$R/flip.md" "bash benchmarks/flip.sh (K=$K NOFLIP_ITERATIONS=$NOFLIP_ITERATIONS TIMEOUT=$TIMEOUT${CASES:+ CASES=\"$CASES\"})"
