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
# 3 ranks x 2 threads, helping each other at the ends of their lists: the
# same bytes, every chunk made, and few made twice (where a helper met the
# chunk's owner: at most the threads of the two)
ranks 3 "$bin" "${job[@]}" --out "$work/three" --threads 2 >/dev/null
same "$work/one" "$work/three"
made=$(tr -d ' \n' < "$work/three/run.json" | sed -n 's/.*"chunks_made_by_rank":\[\([0-9,]*\)\].*/\1/p' | tr ',' '+')
[ -n "$made" ] && [ $((made)) -ge 24 ] && [ $((made)) -le $((24 + 3 * 4)) ] ||
  { echo "FAIL: the 3 ranks made $made chunks of 24" >&2; exit 1; }
echo "3 ranks x 2 threads: the same bytes, chunks made $made = $((made)) of 24"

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

# Killed again, resumed by 3 ranks (each finds another share of the chunks
# done) with one chunk torn as a crash leaves it: the torn one is made again.
rm -rf "$work/killed"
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
torn=$(find "$work/killed/chunks" -name 'chunk_*.bin' | sort | head -1)
truncate -s 1000 "$torn"
ranks 3 "$bin" "${big[@]}" --out "$work/killed" --threads 1 >/dev/null
same "$work/ref" "$work/killed"
reused=$(sed -n 's/.*"chunks_reused": \([0-9]*\).*/\1/p' "$work/killed/run.json")
[ "$reused" -ge 19 ] || { echo "FAIL: 3 ranks reused $reused chunks, expected >= 19" >&2; exit 1; }
echo "killed after $n chunks, one torn, resumed by 3 ranks reusing $reused: the same bytes"
