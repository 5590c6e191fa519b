#!/bin/bash
# Runs the README's five-minute tour as written, in a scratch folder laid out
# as a checkout (build/apps/mechsynth, examples/), and checks what the README
# says of it: the synthesis finds xA = 40 and xO2 = 240 again.
#   tests/readme_tour.sh MECHSYNTH_BINARY SOURCE_DIR
set -euo pipefail
bin=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/build/apps"
ln -s "$bin" "$work/build/apps/mechsynth"
ln -s "$src/examples" "$work/examples"
tour=$(sed -n '/<!-- tour -->/,/^```$/p' "$src/README.md" | sed '1,2d;$d')
[ -n "$tour" ] || { echo "README.md has no tour" >&2; exit 1; }
cd "$work"
bash -euo pipefail -c "$tour"
for f in tour/target.csv tour/fourbar.svg tour/data/meta.json tour/net.msnet tour/fit.linkage tour/fit.svg tour/fit.json; do
  [ -s "$f" ] || { echo "the tour wrote no $f" >&2; exit 1; }
done
# the fitted design, within 1e-4 mm of the one simulated, the fit within 1e-6 mm
/usr/bin/python3 - tour/fit.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
p = r["parameters"]
got = {k: p[k] for k in ("xA", "xO2")} if isinstance(p, dict) else None
assert got is not None, f"parameters: {p}"
assert abs(got["xA"] - 40) < 1e-4 and abs(got["xO2"] - 240) < 1e-4, got
assert r["rmse_mm"] < 1e-6, r["rmse_mm"]
print(f"tour: xA = {got['xA']:.9g}, xO2 = {got['xO2']:.9g}, RMSE {r['rmse_mm']:.3g} mm")
PY
