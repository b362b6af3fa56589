#!/usr/bin/env bash
# Algorithm 1 (`--method qp`) on the paper's Table-2 map: how many QPs at which K, with
# Section 4.5's single row per tet or the six rows of Algorithm 1 as printed, and with
# every QP's full step (as printed) or tetbound's step control (the default). The
# paper reports 6-7 QPs at every size (384 to 83K tets) and does not say which K its
# Table 2 used; tetbound's Table-2 rows (table2.sh) are at K = 5. One process per run,
# each run's per-iteration trace (max K, tets over, inverted, Dist) kept beside the row.
# Run from the repository root:
#
#   bash benchmarks/table2_qp.sh
#
# Results: benchmarks/results/table2_qp.csv and table2_qp.md. Knobs (environment): SIZES
# (cells per side, default the paper's 4 7 9 11 15: 384 to 20K tets), KS ("5 10"),
# CONSTRAINTS ("single"; "single all" adds the six rows), STEPS ("full controlled"),
# TIMEOUT (400 s per run).
set -euo pipefail
cd "$(dirname "$0")/.."
SIZES=${SIZES:-"4 7 9 11 15"}
KS=${KS:-"5 10"}
CONSTRAINTS=${CONSTRAINTS:-"single"}
STEPS=${STEPS:-"full controlled"}
TIMEOUT=${TIMEOUT:-400}
cargo build --release --example table2 >/dev/null 2>&1
bin=target/release/examples/table2
W=benchmarks/work/table2_qp
mkdir -p "$W"
rows=$W/rows.csv
: > "$rows"
for n in $SIZES; do
  for k in $KS; do
    for c in $CONSTRAINTS; do
      for st in $STEPS; do
        trace=$W/n$n-k$k-$c-$st.trace
        if row=$(TABLE2_TRACE=1 timeout "$TIMEOUT" "$bin" "$n" qp "$k" "$c" "$st" 2> "$trace"); then
          echo "$k,$c,$st,$row" >> "$rows"
        else
          echo "$k,$c,$st,$n,,,qp,timeout_or_error,,,,,,,,," >> "$rows"
        fi
        tail -1 "$rows"
      done
    done
  done
done
python3 -B benchmarks/table2_qp_summary.py "$W" "SIZES=\"$SIZES\" KS=\"$KS\" CONSTRAINTS=\"$CONSTRAINTS\" STEPS=\"$STEPS\" TIMEOUT=$TIMEOUT"
