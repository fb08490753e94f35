#!/usr/bin/env bash
# All set-up, then the main job on the bundled default model and texture:
# surfeltex demo (data/models/star.sfl + data/textures/earth.jpg -> textured SFL + PNG renders).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target surfeltex
mkdir -p out
build/tools/surfeltex/surfeltex demo --out-dir out
echo "outputs are in $(pwd)/out: star_textured.sfl (textured model), star.param.sfl (parameterization),"
echo "anchors.json (example anchors), star_front.png and star_35_20.png (renders), stats.json (timings)"
