#!/usr/bin/env bash
# One example's page from `mechsynth view`, opened in headless Chromium
# (Debian's): the page's self-test (#selftest) must find no script error and
# no network request, its own kinematics and its drawn output markers within
# a pixel of the engine's positions at the samples, the mechanism moved
# between two instants, and frames drawn; the page under 1 MB. With a
# target CSV, the page is `synth --view`'s (a local fit, beside its
# cognates), its target drawn; with --samples N, the model's run of N
# samples, all of them on the page, which must stay under 5 MB.
#   view_page.sh MECHSYNTH LINKAGE WORKDIR [TARGET.csv | --samples N]
set -euo pipefail
bin=$1 model=$2 work=$3 target=${4:-} samples=${5:-} most_bytes=1000000
mkdir -p "$work"
if [ "$target" = --samples ]; then
  target="" most_bytes=5000000
  long="$work/$(basename "$model" .linkage)_$samples.linkage"
  sed -E "s/samples [0-9]+/samples $samples/" "$model" > "$long"
  model=$long
fi
name=$(basename "$model" .linkage)${target:+_synth}
page="$work/$name.html"
if [ -n "$target" ]; then
  "$bin" synth "$model" --target "$target" --method local --view "$page" > "$work/$name.log" 2>&1
elif [ -n "$samples" ]; then
  "$bin" view "$model" --samples "$samples" --out "$page" 2> "$work/$name.log"
else
  # a model whose run stops early still gets its page (exit 3 says so)
  "$bin" view "$model" --out "$page" 2> "$work/$name.log" || [ $? = 3 ]
fi
bytes=$(stat -c %s "$page")
[ "$bytes" -lt "$most_bytes" ] || { echo "$name: page of $bytes bytes (at most $most_bytes)"; exit 1; }
if grep -o -E '(src|href)="[a-z]+:' "$page" | grep -v 'data:' | head -1 | grep -q .; then
  echo "$name: the page names an external resource"; exit 1
fi
report=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --user-data-dir="$work/profile-$name" \
  --virtual-time-budget=4000 --dump-dom "file://$page#selftest" 2>/dev/null | sed -n 's/.*<pre id="selftest">\([^<]*\)<.*/\1/p')
echo "$name ($bytes bytes): $report"
/usr/bin/python3 - "$report" "$name" "$target" "$samples" <<'PY'
import json, sys
r, name, target, samples = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
problems = []
if samples and r["samples"] != int(samples): problems.append(f"{r['samples']} samples on the page, not {samples}")
if target and not r["targets"] > 0: problems.append("the target is not drawn")
if r["errors"]: problems.append(f"script errors {r['errors']}")
if r["requests"]: problems.append(f"{r['requests']} network requests")
if not r["kinematic_px"] < 1: problems.append(f"its kinematics {r['kinematic_px']} px from the engine's")
if not r["drawn_px"] < 1: problems.append(f"its markers {r['drawn_px']} px from the engine's")
if not r["moved"]: problems.append("nothing moved between two instants")
if not r["frames"] >= 5: problems.append(f"{r['frames']} frames drawn")
if problems: sys.exit(f"{name}: " + "; ".join(problems))
PY
