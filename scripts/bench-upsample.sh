#!/usr/bin/env bash
# `surfeltex map --upsample` on the demo star (data/models/star.sfl, the earth by the default
# coordinates, the numbered UV grid anchored on the front spike, as `surfeltex demo` maps them):
# the map without and with `--upsample` (auto), both rendered from the front. Writes the
# pictures docs/images/upsample-star-before.png and -after.png (the front spike, cut from
# 1600 x 1600 renders) and the figures (surfels, inserted, texels per spacing, seconds per
# stage of one run, file sizes) to docs/results/upsample.md (RESULTS=path to write elsewhere,
# RESULTS=- to only print).
# Usage: scripts/bench-upsample.sh [BUILD_DIR]   (default build; a Release build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
results=${RESULTS:-docs/results/upsample.md}
surfeltex=$build/tools/surfeltex/surfeltex
[[ -x $surfeltex ]] || { echo "bench-upsample: $surfeltex not found (build first)" >&2; exit 2; }
command -v oiiotool >/dev/null || { echo "bench-upsample: oiiotool not found (scripts/install-deps.sh)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$surfeltex" demo -q --out-dir "$work/demo" >/dev/null
# The demo's frame and layout (pole +Y, phi = 0 towards -Z, equirectangular earth).
map=("$surfeltex" map -q "$work/demo/star.param.sfl" --texture 0=data/textures/earth.jpg
  --texture 1=data/textures/uv_grid_numbered.png --anchors "$work/demo/anchors.json"
  --layout phi-theta --pole 0,1,0 --zero 0,0,-1)
"${map[@]}" -o "$work/before.sfl" --stats "$work/before.json"
"${map[@]}" -o "$work/after.sfl" --stats "$work/after.json" --upsample
for name in before after; do
  "$surfeltex" render -q "$work/$name.sfl" --size 1600x1600 -o "$work/$name.png"
  oiiotool "$work/$name.png" --cut 500x500+550+550 -o "docs/images/upsample-star-$name.png"
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

report=$(python3 - "$work" "$load_before" "$load_after" "$("$surfeltex" --version 2>/dev/null | head -1)" \
  "$(nproc)" <<'PY'
import json, os, sys
work, load_before, load_after, version, cores = sys.argv[1:6]
before = json.load(open(f"{work}/before.json"))["inputs"][0]
after = json.load(open(f"{work}/after.json"))["inputs"][0]
up = after["upsample"]
size = lambda name: os.path.getsize(f"{work}/{name}.sfl") / 1e6
surfels = sum(before["mapping"]["surfels_per_texture"])
print("# Upsampling the demo star")
print()
print("Written by `scripts/bench-upsample.sh` (do not edit by hand): `surfeltex map` of the demo star")
print("(`surfeltex demo`'s parameterization, the earth by the default coordinates, the numbered UV grid")
print("anchored on the front spike) without and with `--upsample` (auto), one run each.")
print()
print(f"Program: {version}; machine: {cores} cores, load average {load_before} before the runs, {load_after} after.")
print()
print("| | without | with `--upsample` |")
print("|---|---|---|")
print(f"| surfels | {surfels} | {surfels + up['inserted']} |")
print(f"| inserted / originals refined | - | {up['inserted']} / {up['refined']} |")
print(f"| texels per surfel spacing (median of the refined) | {up['texels_per_spacing_before']:.1f} | {up['texels_per_spacing_after']:.2f} |")
print(f"| budget capped the spacing | - | {'yes, x %.2f' % up['spacing_scale'] if up['capped'] else 'no'} |")
for stage in ("texture lookup", "upsample", "write"):
    print(f"| seconds: {stage} | {before['seconds'].get(stage, 0):.2f} | {after['seconds'].get(stage, 0):.2f} |")
print(f"| SFL file (MB) | {size('before'):.1f} | {size('after'):.1f} |")
print()
print("![before](../images/upsample-star-before.png) ![after](../images/upsample-star-after.png)")
PY
)
if [[ $results == - ]]; then
  echo "$report"
else
  mkdir -p "$(dirname "$results")"
  echo "$report" >"$results"
  echo "bench-upsample: wrote $results, docs/images/upsample-star-before.png and -after.png"
fi
