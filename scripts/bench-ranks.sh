#!/usr/bin/env bash
# MPI speed-up of `mechsynth dataset` and `mechsynth train` (lambda 0.3),
# timed in one run: the same job as 1 process x 1 thread (the baseline),
# 2 ranks x 1 thread and 1 process x 2 threads; prints each time and its
# ratio to the baseline, the share of training spent in the gathers, and
# checks that the results are the same bytes (the folders all three; the
# weights of 2 ranks and of 2 threads, which cut each batch alike).
# Beside them, the machine's ceiling: two copies of the baseline job run at
# once as independent processes (no sharing at all); 2 x their one time over
# it is the most any 2-way split of the job can gain on this machine now.
# Usage: scripts/bench-ranks.sh [SETS] [TRAIN_SETS]
set -euo pipefail
cd "$(dirname "$0")/.."
sets=${1:-1000000}
train_sets=${2:-40000}
bin=./build/apps/mechsynth
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
job=(dataset examples/fourbar_paper.linkage --random "$sets" --seed 11 --chunk 1000 --no-progress)
timed() {  # label, command... (its output into $work/label.log)
  local label=$1 t0 t1
  shift
  t0=$(date +%s.%N)
  "$@" > "$work/$label.log"
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" -v l="$label" 'BEGIN { printf "%s %.3f\n", l, b - a }'
}
echo "bench ranks: dataset of $sets random sets of the paper's four-bar, chunks of 1000"
base=$(timed base "$bin" "${job[@]}" --threads 1 --out "$work/a" | cut -d' ' -f2)
ranks=$(timed ranks mpirun --oversubscribe -np 2 "$bin" "${job[@]}" --threads 1 --out "$work/b" | cut -d' ' -f2)
threads=$(timed threads "$bin" "${job[@]}" --threads 2 --out "$work/c" | cut -d' ' -f2)
pair=$(timed pair bash -c "\"\$0\" \"\$@\" --out '$work/d' & \"\$0\" \"\$@\" --out '$work/e'; wait" "$bin" "${job[@]}" --threads 1 | cut -d' ' -f2)
rm -rf "$work/d" "$work/e"
for f in params.npy trajectories.npy index.npy meta.json; do cmp "$work/a/$f" "$work/b/$f" && cmp "$work/a/$f" "$work/c/$f"; done
printf '  1 process x 1 thread : %7.2f s (baseline)\n' "$base"
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }
printf '  2 ranks   x 1 thread : %7.2f s  speed-up %s\n' "$ranks" "$(ratio "$base" "$ranks")"
printf '  1 process x 2 threads: %7.2f s  speed-up %s\n' "$threads" "$(ratio "$base" "$threads")"
ceiling() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", 2 * a / b }'; }
printf '  2 lone processes at once: %7.2f s  ceiling %s (2 ranks reach %s of it)\n' "$pair" "$(ceiling "$base" "$pair")" \
  "$(awk -v a="$base" -v r="$ranks" -v p="$pair" 'BEGIN { printf "%.0f %%", 100 * (a / r) / (2 * a / p) }')"
echo "  the three folders: the same bytes"

echo "bench ranks: train, lambda 0.3, 1 epoch on the valid sets of $train_sets random ones, batch 64"
"$bin" dataset examples/fourbar_paper.linkage --random "$train_sets" --seed 12 --no-progress --out "$work/t" >/dev/null
train=(train "$work/t" --lambda 0.3 --epochs 1 --batch 64 --rmse-samples 0 --no-progress)
base=$(timed base "$bin" "${train[@]}" --threads 1 --out "$work/a.msnet" | cut -d' ' -f2)
ranks=$(timed ranks mpirun --oversubscribe -np 2 "$bin" "${train[@]}" --threads 1 --out "$work/b.msnet" | cut -d' ' -f2)
threads=$(timed threads "$bin" "${train[@]}" --threads 2 --out "$work/c.msnet" | cut -d' ' -f2)
pair=$(timed pair bash -c "\"\$0\" \"\$@\" --out '$work/d.msnet' & \"\$0\" \"\$@\" --out '$work/e.msnet'; wait" "$bin" "${train[@]}" --threads 1 | cut -d' ' -f2)
cmp "$work/b.msnet" "$work/c.msnet"
printf '  1 process x 1 thread : %7.2f s (baseline)\n' "$base"
printf '  2 ranks   x 1 thread : %7.2f s  speed-up %s\n' "$ranks" "$(ratio "$base" "$ranks")"
printf '  1 process x 2 threads: %7.2f s  speed-up %s\n' "$threads" "$(ratio "$base" "$threads")"
printf '  2 lone processes at once: %7.2f s  ceiling %s (2 ranks reach %s of it)\n' "$pair" "$(ceiling "$base" "$pair")" \
  "$(awk -v a="$base" -v r="$ranks" -v p="$pair" 'BEGIN { printf "%.0f %%", 100 * (a / r) / (2 * a / p) }')"
echo "  2 ranks' $(grep gathers "$work/ranks.log" | sed 's/^ *//')"
echo "  the weights of 2 ranks and of 2 threads: the same bytes"
