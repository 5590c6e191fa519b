#!/usr/bin/env bash
# `mpirun -np 2 mechsynth train`: data-parallel training, 2 ranks x 1 thread,
# gives the weights of 1 process x 2 threads bit for bit (the same two parts
# of every batch, summed in the same order), with the physics term on; and a
# run of 2 ranks resumed by 1 process x 2 threads ends with the same bytes.
# Usage: train_ranks.sh MECHSYNTH MPIEXEC SOURCE_DIR
set -euo pipefail
bin=$1 mpiexec=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$bin" dataset "$src/examples/fourbar_paper.linkage" --random 2400 --seed 3 --out "$work/d" --no-progress >/dev/null
train=(train "$work/d" --lambda 0.3 --rmse-samples 64 --batch 32 --seed 4 --no-progress)
"$bin" "${train[@]}" --epochs 2 --threads 2 --out "$work/one.msnet" >/dev/null
"$mpiexec" --oversubscribe -np 2 "$bin" "${train[@]}" --epochs 2 --threads 1 --out "$work/two.msnet" >/dev/null
cmp "$work/one.msnet" "$work/two.msnet" || { echo "FAIL: 2 ranks' weights differ from 1 process x 2 threads'" >&2; exit 1; }
echo "2 ranks x 1 thread: the weights of 1 process x 2 threads, bit for bit"
"$mpiexec" --oversubscribe -np 2 "$bin" "${train[@]}" --epochs 1 --threads 1 --out "$work/resumed.msnet" >/dev/null
"$bin" "${train[@]}" --epochs 2 --threads 2 --resume --out "$work/resumed.msnet" >/dev/null 2>&1
cmp "$work/one.msnet" "$work/resumed.msnet" || { echo "FAIL: the resumed run's weights differ" >&2; exit 1; }
echo "1 epoch on 2 ranks, resumed by 1 process x 2 threads: the same bytes"
