#!/usr/bin/env bash
# One example's page from `mechsynth view`, driven in Chromium by
# view_interaction.mjs (playwright-core, installed by scripts/install-deps.sh).
#   view_interaction.sh MECHSYNTH LINKAGE WORKDIR
set -euo pipefail
bin=$1 model=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
page="$work/$(basename "$model" .linkage).interaction.html"
"$bin" view "$model" --out "$page" 2> /dev/null
timeout 120 node "$here/view_interaction.mjs" "$page"
