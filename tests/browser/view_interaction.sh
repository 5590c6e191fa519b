#!/usr/bin/env bash
# One example's page from `mechsynth view`, driven in Chromium by
# view_interaction.mjs (playwright-core, installed by scripts/install-deps.sh).
# With a target CSV, the page is `synth --view`'s: the fit beside its cognates.
#   view_interaction.sh MECHSYNTH LINKAGE WORKDIR [TARGET.csv]
set -euo pipefail
bin=$1 model=$2 work=$3 target=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
page="$work/$(basename "$model" .linkage)${target:+_synth}.interaction.html"
if [ -n "$target" ]; then
  "$bin" synth "$model" --target "$target" --method local --view "$page" > /dev/null 2>&1
else
  "$bin" view "$model" --out "$page" 2> /dev/null
fi
timeout 120 node "$here/view_interaction.mjs" "$page"
