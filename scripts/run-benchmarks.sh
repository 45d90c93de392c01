#!/usr/bin/env bash
# Runs every Google Benchmark program of the build and writes JSON reports beside them.
set -euo pipefail
build=${1:-build}
out="$build/bench-results"
mkdir -p "$out"
found=0
for b in "$build"/bench/bench_*; do
  [ -x "$b" ] || continue
  found=1
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_out="$out/$name.json" --benchmark_out_format=json
done
[ "$found" = 1 ] || { echo "no benchmark programs in $build/bench" >&2; exit 1; }
echo "JSON reports in $out"
