#!/usr/bin/env bash
# The paper's Table 2 (Section 5.5) reproduced: the map
# f(x,y,z) = (x, y + x^2 sin(5 pi x), z + x^2 cos(5 pi x)) on Kuhn grids of the unit cube,
# projected to K = 5 with the rest mesh as reference, by Algorithm 1 (qp, up to QP_MAX_N)
# and by the fast method (all sizes). One process per run; results in
# benchmarks/results/table2.csv and table2.md.
# Run from the repository root: bash benchmarks/table2.sh
set -euo pipefail
cd "$(dirname "$0")/.."
SIZES=${SIZES:-"4 7 9 11 15 19 24 37 55"}   # 6 n^3 tets: 384, 2K, 4K, 8K, 20K, 41K, 83K, 304K, 998K
QP_MAX_N=${QP_MAX_N:-11}
TIMEOUT=${TIMEOUT:-900}
cargo build --release --example table2 >/dev/null 2>&1
bin=target/release/examples/table2
out=benchmarks/results/table2.csv
tmp=$(mktemp)
{
  echo "# machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/ {print $2}') GiB"
  echo "# date: $(date -u '+%Y-%m-%d %H:%M UTC'); git $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src Cargo.toml benchmarks/table2.rs || echo -dirty); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# command: bash benchmarks/table2.sh (SIZES=\"$SIZES\" QP_MAX_N=$QP_MAX_N TIMEOUT=$TIMEOUT)"
  echo "n,vertices,tets,method,status,iterations,total_s,per_iteration_s,ssvd_s,solve_s,setup_s,max_k,dist_to_source,peak_rss_mib"
} > "$tmp"
for n in $SIZES; do
  methods="fast"
  [ "$n" -le "$QP_MAX_N" ] && methods="qp fast"
  for m in $methods; do
    if row=$(timeout "$TIMEOUT" "$bin" "$n" "$m"); then echo "$row" >> "$tmp"; else echo "$n,,,$m,timeout_or_error,,,,,,,,," >> "$tmp"; fi
    tail -1 "$tmp"
  done
done
mv "$tmp" "$out"
python3 - "$out" > benchmarks/results/table2.md <<'PY'
import csv, sys
lines = open(sys.argv[1]).read().splitlines()
meta = [l[2:] for l in lines if l.startswith('# ')]
rows = list(csv.DictReader([l for l in lines if not l.startswith('#')]))
print("# The paper's Table 2 reproduced (K = 5)\n")
for m in meta: print("- " + m)
print("\nPaper (MATLAB quadprog, one process, 3.4 GHz i7): 384 tets 6 iterations 1.8 s; 2K 6 / 10 s; 4K 7 / 26 s; 8K 6 / 48 s; 20K 6 / 147 s; 40K 6 / 325 s; 83K 6 / 935 s.\n")
cols = ["n","vertices","tets","method","status","iterations","total_s","per_iteration_s","ssvd_s","solve_s","setup_s","max_k","dist_to_source","peak_rss_mib"]
print("| " + " | ".join(cols) + " |")
print("|" + "---|" * len(cols))
for r in rows: print("| " + " | ".join(r.get(c, "") or "" for c in cols) + " |")
PY
cat benchmarks/results/table2.md
