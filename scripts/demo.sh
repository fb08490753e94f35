#!/usr/bin/env bash
# All set-up, then the main job on the bundled default model and texture.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
mkdir -p out
if [[ -x build/tools/surfeltex/surfeltex ]] && build/tools/surfeltex/surfeltex demo --help >/dev/null 2>&1; then
  build/tools/surfeltex/surfeltex demo --out-dir out
else
  build/tools/sfl2text/sfl2text --info data/models/star.sfl
  build/tools/sfl2text/sfl2text data/models/star.sfl out/star_positions.txt out/star_normals.txt
  echo "wrote out/star_positions.txt and out/star_normals.txt"
fi
