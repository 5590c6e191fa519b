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
