#!/usr/bin/env bash
# `mpirun -np 2 mechsynth dataset`: the folder two ranks write is byte for
# byte one process's (data, meta.json, job.json); a run whose ranks are
# killed half-way is resumed by a rerun with another rank and thread count,
# taking the chunks done, and gives the same bytes again.
# Usage: dataset_ranks.sh MECHSYNTH MPIEXEC SOURCE_DIR
set -euo pipefail
bin=$1 mpiexec=$2 src=$3
model="$src/examples/fourbar_paper.linkage"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# OpenMPI refuses root unless told; CI runs as root. Two ranks on any core count.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
ranks() { local n=$1; shift; "$mpiexec" --oversubscribe -np "$n" "$@"; }
same() {  # folder a, folder b
  for f in params.npy trajectories.npy index.npy meta.json job.json; do
    cmp "$1/$f" "$2/$f" || { echo "FAIL: $1/$f and $2/$f differ" >&2; exit 1; }
  done
}
job=(dataset "$model" --random 6000 --seed 5 --chunk 250 --no-progress)
"$bin" "${job[@]}" --out "$work/one" --threads 1 >/dev/null
ranks 2 "$bin" "${job[@]}" --out "$work/two" --threads 1 >/dev/null
same "$work/one" "$work/two"
grep -q '"ranks": 2' "$work/two/run.json"
echo "2 ranks: the same bytes as 1 process"

# Killed half-way: 2 ranks on a job of some seconds, killed once chunks are on disk.
big=(dataset "$model" --random 120000 --seed 9 --chunk 500 --no-progress)
"$bin" "${big[@]}" --out "$work/ref" --threads 2 >/dev/null
ranks 2 "$bin" "${big[@]}" --out "$work/killed" --threads 1 >/dev/null 2>&1 &
launcher=$!
for _ in $(seq 1 600); do
  n=$( (find "$work/killed/chunks" -name 'chunk_*' 2>/dev/null || true) | wc -l)
  [ "$n" -ge 20 ] && break
  sleep 0.05
done
kill -9 "$launcher" 2>/dev/null || true
pkill -9 -f -- "--out $work/killed" 2>/dev/null || true
wait "$launcher" 2>/dev/null || true
[ ! -f "$work/killed/meta.json" ] || { echo "FAIL: the job finished before the kill; make it larger" >&2; exit 1; }
# the rerun: another rank count and thread count
"$bin" "${big[@]}" --out "$work/killed" --threads 2 >/dev/null
same "$work/ref" "$work/killed"
reused=$(sed -n 's/.*"chunks_reused": \([0-9]*\).*/\1/p' "$work/killed/run.json")
[ "$reused" -ge 20 ] || { echo "FAIL: the rerun reused $reused chunks, expected >= 20" >&2; exit 1; }
echo "killed after $n chunks, resumed by 1 process x 2 threads reusing $reused: the same bytes"
