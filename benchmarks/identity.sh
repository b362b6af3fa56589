#!/usr/bin/env bash
# Same input, same output: runs two tetbound binaries on the same cases and compares every
# output mesh byte for byte and every report row but its seconds column. For refactors
# that must not change behaviour.
#
#   bash benchmarks/identity.sh BASE [HEAD_BINARY]
#
# BASE is a git revision: its binary is built in a worktree under benchmarks/work/identity
# (its own target dir), unless BASE_BIN names one already built from it. HEAD_BINARY
# defaults to target/release/tetbound (built first).
# Needs tetgen and libcgal-demo (the surfaces). Writes benchmarks/results/identity.md.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:?usage: bash benchmarks/identity.sh BASE [HEAD_BINARY]}
work=benchmarks/work/identity
mkdir -p "$work"
work=$(cd "$work" && pwd)

head_bin=${2:-}
if [ -z "$head_bin" ]; then
  cargo build --release -q
  head_bin=$PWD/target/release/tetbound
fi
base_bin=${BASE_BIN:-}
if [ -z "$base_bin" ]; then
  if [ ! -d "$work/base-tree" ]; then
    git worktree add -f "$work/base-tree" "$base" >/dev/null
  else
    git -C "$work/base-tree" checkout -q --detach "$base"
  fi
  (cd "$work/base-tree" && CARGO_TARGET_DIR="$work/base-target" cargo build --release -q)
  base_bin=$work/base-target/release/tetbound
fi

# inputs: the two CGAL fixtures and TetGen meshes of libcgal-demo surfaces
in=$work/inputs
mkdir -p "$in"
fixtures=$PWD/tests/data/cgal
for s in hand elephant; do
  for sw in pq1.2Y pq1.2; do
    d=$in/$s-$sw
    [ -f "$d/$s.1.ele" ] && continue
    mkdir -p "$d"
    tar xzf /usr/share/doc/libcgal-dev/data.tar.gz -O "data/meshes/$s.off" > "$d/$s.off"
    (cd "$d" && tetgen -Q"$sw" "$s.off" >/dev/null)
  done
done

# name | arguments (OUT is replaced by the output directory)
cases=(
  "readme|improve $fixtures/hand-odt.mesh -o OUT/hand-k5.vtk -K 5 --report OUT/r.csv -q"
  "cgal-femur-pin-fast|improve $fixtures/femur-default.mesh -o OUT/f.mesh --boundary pin -K 18 --method fast --report OUT/r.csv -q"
  "cgal-hand-slide|improve $fixtures/hand-odt.mesh -o OUT/h.mesh --boundary slide --report OUT/r.csv -q"
  "cgal-hand-pin-floor|improve $fixtures/hand-odt.mesh -o OUT/h.mesh --pin-boundary -K 4 --report OUT/r.csv -q"
  "tg-elephant-flip-fast|improve $in/elephant-pq1.2/elephant.1 -o OUT/e.1 --to tetgen --method fast --flip-valence3 --report OUT/r.csv -q"
  "tg-elephant-fewest|improve $in/elephant-pq1.2Y/elephant.1 -o OUT/e.msh --fewest-flips --method fast --report OUT/r.csv -q"
  "tg-hand-split-pin|improve $in/hand-pq1.2Y/hand.1 -o OUT/h.mesh --split-boundary-tets --boundary pin -K 12 --method fast --report OUT/r.csv -q"
  "tg-hand-free-fast-best|improve $in/hand-pq1.2Y/hand.1 -o OUT/h.vtk --method fast --best OUT/best.vtk --report OUT/r.csv -q"
  "tg-elephant-slide|improve $in/elephant-pq1.2Y/elephant.1 -o OUT/e.vtk --boundary slide --report OUT/r.csv -q"
  "convert-gmsh|convert $fixtures/femur-default.mesh OUT/f.msh"
  "quality|quality $fixtures/hand-odt.mesh $in/hand-pq1.2Y/hand.1 --bound 5 --out OUT/q.csv --per-tet OUT/t.csv"
)

# a report row without its seconds column, and without the written column (the output's
# path, which names the base's or the head's directory)
strip_seconds() {
  python3 -c 'import csv,sys
rows=list(csv.reader(open(sys.argv[1])))
drop={rows[0].index(c) for c in ("seconds","written") if c in rows[0]}
for r in rows:
    print(",".join(c for k,c in enumerate(r) if k not in drop))' "$1"
}

out=benchmarks/results/identity.md
{
  echo "# Same outputs: $(git rev-parse --short "$base") vs $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src || echo -dirty)"
  echo
  echo "$(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')."
  echo "Command: \`bash benchmarks/identity.sh $base\`. Every file a case writes is compared byte for byte"
  echo "(report CSVs without their seconds column), and the exit codes must agree."
  echo
  echo "| case | exit (base, head) | files | identical |"
  echo "|---|---|---:|---|"
} > "$out"
fail=0
for c in "${cases[@]}"; do
  name=${c%%|*}
  args=${c#*|}
  for side in base head; do
    d=$work/out/$name/$side
    rm -rf "$d"; mkdir -p "$d"
    bin=$base_bin; [ $side = head ] && bin=$head_bin
    set +e
    # shellcheck disable=SC2086
    $bin ${args//OUT/$d} 2> "$d.stderr"
    echo $? > "$d.rc"
    set -e
    for f in "$d"/*.csv; do
      [ -f "$f" ] && strip_seconds "$f" > "$f.noseconds" && rm "$f"
    done
  done
  b=$work/out/$name/base; h=$work/out/$name/head
  n=$(ls "$b" | wc -l)
  same=yes
  diff -rq "$b" "$h" >/dev/null || same=no
  [ "$(cat "$b.rc")" = "$(cat "$h.rc")" ] || same=no
  [ $same = yes ] || fail=1
  echo "| $name | $(cat "$b.rc"), $(cat "$h.rc") | $n | $same |" >> "$out"
done
cat "$out"
exit $fail
