#!/usr/bin/env bash
# Draws docs/images/readme-spot.png, the README's "texture your own model" picture, with the
# README's own commands on the bundled cow (tests/data/models/spot.xyzn).
# Usage: scripts/readme-picture.sh [BUILD_DIR]   (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
surfeltex=${1:-build}/tools/surfeltex/surfeltex
[[ -x $surfeltex ]] || { echo "readme-picture: $surfeltex not found (build first)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$surfeltex" import tests/data/models/spot.xyzn -o "$work/my_model.sfl"
"$surfeltex" run "$work/my_model.sfl" --texture 0=data/textures/uv_grid_numbered.png \
    -o "$work/my_model.textured.sfl" --render --view 60,15 --size 600x600
mv "$work/my_model.textured.png" docs/images/readme-spot.png
echo "readme-picture: wrote docs/images/readme-spot.png"
