#!/usr/bin/env bash
# `mpirun -np 2 mechsynth compare`: the ranks share the cases and rank 0
# writes one report, the same as one process's but for the times (every
# result, table and statistic; the times of one process vary run to run).
# Usage: compare_ranks.sh MECHSYNTH MPIEXEC SOURCE_DIR
set -euo pipefail
bin=$1 mpiexec=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
job=(compare --network "$src/examples/networks/lambda0.3.msnet" --methods surrogate hybrid local --cases 9 --seed 3
     --no-progress)
"$bin" "${job[@]}" --threads 2 --out "$work/one" >/dev/null
"$mpiexec" --oversubscribe -np 2 "$bin" "${job[@]}" --threads 1 --out "$work/two" > "$work/two.txt"
untimed() { grep -v '"wall_s"\|"ms_median"\|"ms_mean"' "$1"; }
diff <(untimed "$work/one/report.json") <(untimed "$work/two/report.json") ||
  { echo "FAIL: the reports of 2 ranks and of 1 process differ beyond their times" >&2; exit 1; }
[ "$(grep -c '^| ' "$work/two.txt")" -eq 4 ] || { echo "FAIL: rank 0 alone should print the table" >&2; exit 1; }
echo "2 ranks: the report of 1 process (but for the times), printed once"

# the lambda sweep: the ranks share the networks (whole networks, each one
# a lone process trains: the same bytes), rank 0 writes the one report
"$bin" dataset "$src/examples/fourbar_paper.linkage" --random 160 --seed 9 --no-progress --out "$work/ds" >/dev/null
sweep=(compare --methods surrogate --cases 3 --overlays 0 --threads 1 --no-progress --lambda-sweep "$work/ds"
       --sweep-lambdas 0,1 --sweep-seeds 2 --sweep-epochs 1)
"$bin" "${sweep[@]}" --out "$work/s1" 2>/dev/null >/dev/null
"$mpiexec" --oversubscribe -np 2 "$bin" "${sweep[@]}" --out "$work/s2" 2> "$work/s2.err" >/dev/null
for n in lambda0_seed1 lambda0_seed2 lambda1_seed1 lambda1_seed2; do
  cmp "$work/s1/sweep/$n.msnet" "$work/s2/sweep/$n.msnet" ||
    { echo "FAIL: network $n of 2 ranks is not 1 process's" >&2; exit 1; }
done
[ "$(grep -c '^rank 1: network' "$work/s2.err")" -eq 2 ] || { echo "FAIL: rank 1 should train 2 of the 4 networks" >&2; exit 1; }
unpathed() { grep -v '"wall_s"\|"ms_median"\|"ms_mean"\|"network"' "$1"; }
diff <(unpathed "$work/s1/report.json") <(unpathed "$work/s2/report.json") ||
  { echo "FAIL: the sweep reports of 2 ranks and of 1 process differ" >&2; exit 1; }
echo "2 ranks: the sweep's 4 networks (bytes) and report of 1 process"
