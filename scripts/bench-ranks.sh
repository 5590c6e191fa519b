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
# The machine is shared and its speed drifts over minutes: the four are run
# in ROUNDS interleaved rounds, each round's ratios taken within it, and the
# medians reported beside every round's.
# Usage: scripts/bench-ranks.sh [SETS] [TRAIN_SETS] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
sets=${1:-1000000}
train_sets=${2:-40000}
rounds=${3:-3}
bin=./build/apps/mechsynth
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
timed() {  # label, command... (its output into $work/label.log); prints the seconds
  local label=$1 t0 t1
  shift
  t0=$(date +%s.%N)
  "$@" > "$work/$label.log"
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}
median() { tr ' ' '\n' | grep . | sort -g | awk '{ v[NR] = $1 } END { printf "%.2f", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }
# one round of the four: job (an array name), output suffix; sets base ranks threads pair (seconds)
round() {
  local -n cmd=$1
  local ext=$2
  rm -rf "$work"/a$ext* "$work"/b$ext* "$work"/c$ext*
  base=$(timed base "$bin" "${cmd[@]}" --threads 1 --out "$work/a$ext")
  ranks=$(timed ranks mpirun --oversubscribe -np 2 "$bin" "${cmd[@]}" --threads 1 --out "$work/b$ext")
  threads=$(timed threads "$bin" "${cmd[@]}" --threads 2 --out "$work/c$ext")
  pair=$(timed pair bash -c "\"\$0\" \"\$@\" --out '$work/d$ext' & \"\$0\" \"\$@\" --out '$work/e$ext'; wait" "$bin" "${cmd[@]}" --threads 1)
  rm -rf "$work"/d$ext* "$work"/e$ext*
}
report() {  # round number; prints that round's times and ratios
  awk -v i="$1" -v b="$base" -v r="$ranks" -v t="$threads" -v p="$pair" 'BEGIN {
    printf "  round %d: 1x1 %6.2f s | 2 ranks %6.2f s (%.2fx) | 2 threads %6.2f s (%.2fx) | 2 lone at once %6.2f s (ceiling %.2f)\n",
           i, b, r, b / r, t, b / t, p, 2 * b / p }'
}
summary() {  # the rounds' lines on stdin: medians of the per-round ratios
  local lines
  lines=$(cat)
  local rr tr cr
  rr=$(awk '{ printf "%s ", $1 / $2 }' <<< "$lines" | median)
  tr=$(awk '{ printf "%s ", $1 / $3 }' <<< "$lines" | median)
  cr=$(awk '{ printf "%s ", 2 * $1 / $4 }' <<< "$lines" | median)
  echo "  median of the rounds: 2 ranks ${rr}x, 2 threads ${tr}x, ceiling ${cr}x (2 ranks reach $(awk -v a="$rr" -v c="$cr" 'BEGIN { printf "%.0f %%", 100 * a / c }') of it)"
}

echo "bench ranks: dataset of $sets random sets of the paper's four-bar, chunks of 1000, $rounds rounds"
job=(dataset examples/fourbar_paper.linkage --random "$sets" --seed 11 --chunk 1000 --no-progress)
lines=""
for i in $(seq 1 "$rounds"); do
  round job ""
  for f in params.npy trajectories.npy index.npy meta.json; do cmp "$work/a/$f" "$work/b/$f" && cmp "$work/a/$f" "$work/c/$f"; done
  lines+="$base $ranks $threads $pair"$'\n'
  report "$i"
done
summary <<< "${lines%$'\n'}"
echo "  every round's three folders: the same bytes"
rm -rf "$work"/a "$work"/b "$work"/c

echo "bench ranks: train, lambda 0.3, 1 epoch on the valid sets of $train_sets random ones, batch 64, $rounds rounds"
"$bin" dataset examples/fourbar_paper.linkage --random "$train_sets" --seed 12 --no-progress --out "$work/t" >/dev/null
train=(train "$work/t" --lambda 0.3 --epochs 1 --batch 64 --rmse-samples 0 --no-progress)
lines=""
for i in $(seq 1 "$rounds"); do
  round train ".msnet"
  cmp "$work/b.msnet" "$work/c.msnet"
  lines+="$base $ranks $threads $pair"$'\n'
  report "$i"
  echo "    2 ranks' $(grep gathers "$work/ranks.log" | sed 's/^ *//')"
done
summary <<< "${lines%$'\n'}"
echo "  every round's weights of 2 ranks and of 2 threads: the same bytes"
