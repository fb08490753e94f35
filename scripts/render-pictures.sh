#!/usr/bin/env bash
# Draws docs/images/render-star-textured.png (docs/render.md): the bundled star mapped with the
# numbered UV grid by its default coordinates, rendered one colour per surfel and with
# `--textured`, side by side.
# Usage: scripts/render-pictures.sh [BUILD_DIR]   (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
surfeltex=${1:-build}/tools/surfeltex/surfeltex
[[ -x $surfeltex ]] || { echo "render-pictures: $surfeltex not found (build first)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
grid=data/textures/uv_grid_numbered.png
"$surfeltex" run -q data/models/star.sfl --texture 0=$grid -o "$work/star.textured.sfl"
"$surfeltex" render -q "$work/star.textured.sfl" -o "$work/per-surfel.png" --view 35,20 --size 500x500
"$surfeltex" render -q "$work/star.textured.sfl" -o "$work/textured.png" --view 35,20 --size 500x500 \
    --textured --texture 0=$grid
oiiotool "$work/per-surfel.png" "$work/textured.png" --mosaic 2x1 -o docs/images/render-star-textured.png
echo "render-pictures: wrote docs/images/render-star-textured.png"
