#!/bin/bash
# Alternates two mechsynth binaries' `bench engine`, `bench dataset` and
# `bench train` (A, B, A, B, ...) so that the machine's drift falls on both,
# and prints each figure's median per binary and the ratio B / A.
#   scripts/ab-bench.sh BIN_A BIN_B [ROUNDS=5]
set -euo pipefail
a=$(realpath "$1"); b=$(realpath "$2"); rounds=${3:-5}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cd "$work"
for ((i = 0; i < rounds; ++i)); do
  for side in a b; do
    bin=$a; [ "$side" = b ] && bin=$b
    for what in engine dataset train; do
      "$bin" bench "$what" 2>/dev/null | grep "^bench $what:" | sed "s/^/$side /" >> results.txt
    done
  done
done
/usr/bin/python3 - results.txt <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    side, _, what, *pairs = line.split()
    for p in pairs:
        k, v = p.split("=")
        runs.setdefault((what.rstrip(":"), k), {}).setdefault(side, []).append(float(v))
keep = {("engine", "nosens_us"), ("engine", "sens_us"), ("dataset", "sims_per_s"), ("train", "samples_per_s"),
        ("train", "infer_one_ms")}
for (what, k), sides in sorted(runs.items()):
    if (what, k) not in keep or "a" not in sides or "b" not in sides: continue
    ma, mb = statistics.median(sides["a"]), statistics.median(sides["b"])
    print(f"{what:8s} {k:14s} A {ma:10.4g}  B {mb:10.4g}  B/A {mb / ma:.3f}  ({len(sides['a'])} runs each)")
PY
