#!/usr/bin/env bash
# One Table-2 case (benchmarks/table2.sh) run by two revisions of tetbound, interleaved,
# RUNS times each, so the machine's drift hits both alike: the medians and their ratio.
# Results: benchmarks/results/table2_ab.{csv,md}. Run from the repository root:
#
#   BASE=2ec4158 N=24 RUNS=7 bash benchmarks/table2_ab.sh     (defaults; NEW defaults to HEAD)
#
# N is the grid size (6 N^3 tets: 24 is the paper's 83K case). Each revision is built in
# its own git worktree under benchmarks/work/ab/.
set -euo pipefail
cd "$(dirname "$0")/.."
BASE=${BASE:-2ec4158}
NEW=${NEW:-HEAD}
N=${N:-24}
RUNS=${RUNS:-7}
W=benchmarks/work/ab
mkdir -p "$W"
build() {  # build REV: prints the path of its table2 example binary
  local rev dir
  rev=$(git rev-parse --short "$1")
  dir=$W/$rev
  [[ -d $dir ]] || git worktree add --detach "$dir" "$rev" >/dev/null 2>&1
  (cd "$dir" && cargo build --release --example table2 >/dev/null 2>&1)
  cp "$dir/target/release/examples/table2" "$W/table2-$rev"
  echo "$W/table2-$rev"
}
base_bin=$(build "$BASE")
new_bin=$(build "$NEW")
csv=benchmarks/results/table2_ab.csv
{
  echo "# machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# date: $(date -u '+%Y-%m-%d %H:%M UTC'); base $(git rev-parse --short "$BASE"), new $(git rev-parse --short "$NEW")"
  echo "# command: BASE=$BASE NEW=$NEW N=$N RUNS=$RUNS bash benchmarks/table2_ab.sh"
  echo "run,revision,status,iterations,total_s,setup_s,solve_s"
} > "$csv.tmp"
for r in $(seq "$RUNS"); do
  for which in base new; do
    bin=$base_bin; rev=$BASE
    [[ $which == new ]] && { bin=$new_bin; rev=$NEW; }
    row=$("$bin" "$N" fast)
    IFS=, read -r _ _ _ _ status iters total _ _ solve setup _ <<< "$row"
    echo "$r,$(git rev-parse --short "$rev"),$status,$iters,$total,$setup,$solve" >> "$csv.tmp"
  done
done
mv "$csv.tmp" "$csv"
python3 - "$csv" > benchmarks/results/table2_ab.md <<'PY'
import csv, statistics, sys
lines = open(sys.argv[1]).read().splitlines()
rows = list(csv.DictReader([l for l in lines if not l.startswith('#')]))
print("# One Table-2 case, two revisions, interleaved runs\n")
for l in lines:
    if l.startswith('# '): print("- " + l[2:])
revs = list(dict.fromkeys(r["revision"] for r in rows))
print("\n| revision | runs | status | iterations | total s (median) | min | max | setup s (median) | solve s (median) |")
print("|---|---|---|---|---|---|---|---|---|")
med = {}
for v in revs:
    rs = [r for r in rows if r["revision"] == v]
    t = [float(r["total_s"]) for r in rs]
    med[v] = statistics.median(t)
    print(f"| {v} | {len(rs)} | {','.join(sorted(set(r['status'] for r in rs)))} | {','.join(sorted(set(r['iterations'] for r in rs)))} | {med[v]:.3f} | {min(t):.3f} | {max(t):.3f} | "
          f"{statistics.median(float(r['setup_s']) for r in rs):.3f} | {statistics.median(float(r['solve_s']) for r in rs):.3f} |")
if len(revs) == 2:
    print(f"\nRatio of medians, {revs[1]} / {revs[0]}: {med[revs[1]] / med[revs[0]]:.3f}")
PY
cat benchmarks/results/table2_ab.md
