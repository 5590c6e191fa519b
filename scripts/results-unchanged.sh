#!/bin/bash
# Writes every example's simulation (with sensitivities), a 300-set dataset and
# a 2-epoch training with one mechsynth binary into OUT, with the run times
# blanked, so that two binaries' folders compare byte for byte: the check that
# a refactoring leaves the results unchanged.
#   scripts/results-unchanged.sh BIN OUT      then   diff -r OUT_A OUT_B
set -euo pipefail
bin=$(realpath "$1"); out=$(realpath -m "$2")
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$out"; mkdir -p "$out/simulate" "$out/train"
cd "$out"
for model in "$here"/examples/*.linkage; do
  name=$(basename "$model" .linkage)
  # A model that stops singular still writes what it simulated; keep its exit code.
  set +e
  "$bin" simulate "$model" --sensitivities --csv "simulate/$name.csv" \
      --json "simulate/$name.json" > "simulate/$name.stdout" 2>&1
  echo "exit $?" >> "simulate/$name.stdout"
  set -e
done
"$bin" dataset "$here/examples/fourbar_paper.linkage" --random 300 --seed 7 \
    --threads 2 --out dataset --no-progress > dataset.stdout 2>&1
"$bin" train dataset --out train/net.bin --epochs 2 --seed 7 --threads 2 \
    --rmse-samples 20 --no-progress > train.stdout 2>&1
# Three syntheses: a timed hybrid from a shipped network, case A's global
# search (five timed points) and a path's (its timing free).
"$bin" simulate "$here/examples/fourbar_paper.linkage" --set xA=40 --csv sim40.csv > /dev/null 2>&1
(echo t,x,y; tail -n +2 sim40.csv | cut -d, -f1-3) > target40.csv
mkdir -p synth
"$bin" synth "$here/examples/fourbar_paper.linkage" --target target40.csv --method hybrid \
    --network "$here/examples/networks/lambda0.3.msnet" --json synth/hybrid.json > synth/hybrid.stdout 2>&1
"$bin" synth "$here/examples/classical/fourbar9.linkage" --target "$here/examples/classical/case_a.csv" \
    --method global --vars r1 r2 r3 r4 rcx rcy --bound r1=0:50 r2=0:50 r3=0:50 r4=0:50 rcx=-50:50 rcy=-50:50 \
    --require grashof-crank --starts 64 --seed 1 --json synth/case_a.json > synth/case_a.stdout 2>&1
"$bin" synth "$here/examples/classical/fourbar9.linkage" --target "$here/examples/classical/d_foot_path.csv" \
    --require min-transmission=20 --solutions 3 --seed 1 --json synth/foot.json > synth/foot.stdout 2>&1
# Run times differ between runs; everything else must not.
rm -f dataset/.lock train/net.bin.checkpoint
sed -i -E 's/"wall_s": *[0-9.e+-]+/"wall_s": 0/' simulate/*.json dataset/*.json
sed -i -E 's/, [0-9.e+]+ us$/, T us/' simulate/*.stdout
sed -i -E "s/; [0-9.e+-]+ s -> /; T s -> /" dataset.stdout
sed -i -E 's/\| +[0-9.]+ +[0-9.]+$/| T/' train.stdout
sed -i -E 's/^(([^,]*,){12}).*$/\1T/' train/net.bin.epochs.csv
# A synthesis's count of simulations is its cost, not its result: kept apart.
grep -h '"simulator_calls"' synth/*.json > synth.calls || true
sed -i -E 's/"(wall_s|simulator_calls)": *[0-9.e+-]+/"\1": 0/' synth/*.json
sed -i -E 's/, [0-9]+ simulator calls, [0-9.e+]+ ms;/, N simulator calls, T ms;/' synth/*.stdout
echo "$out: $(find . -type f | wc -l) files"
