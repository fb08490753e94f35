#!/usr/bin/env bash
# Regenerates every page of docs/results/ from measured runs on this machine:
#   models.md    scripts/measure-models.sh on the bundled models (tests/data/models), and on
#                EXTRA_MODELS (a folder of NAME.xyzn + NAME.off) into models-extra.md if set
#                (EXTRA_TITLE: its heading);
#   sfl2text.md  scripts/bench-sfl2text.sh (1 M surfels);
#   viewer.md    scripts/viewer-benchmark.sh (it starts its own virtual X server);
#   frame.md     scripts/measure-frame.sh (the default frame on the head FRAME_MODEL names, igea;
#                with pictures; skipped if unset);
#   every other scripts/bench-*.sh that writes a page there (bench-patches.sh: patches.md and
#                the eye pictures, when PATCH_MODELS and PATCH_TEXTURES name the models and
#                textures the project does not ship).
# Usage: scripts/results.sh [BUILD_DIR]   (a Release build; default build)
# Env: ONLY="models sfl2text ..." to regenerate some pages only.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
only=${ONLY:-}
wanted() { [[ -z $only || " $only " == *" $1 "* ]]; }
surfeltex=$build/tools/surfeltex/surfeltex
[[ -x $surfeltex ]] || { echo "results: $surfeltex not found (build first)" >&2; exit 1; }

models_page() { # TITLE MODELS_DIR OUT
  local title=$1 dir=$2 out=$3 tmp shown=$2
  [[ $dir = /* ]] && shown="the folder EXTRA_MODELS names"
  tmp=$(mktemp "$out.XXXXXX")
  {
    echo "# $title"
    echo
    echo "Written by \`scripts/results.sh\` (\`scripts/measure-models.sh\`; do not edit by hand):"
    echo "\`surfeltex parameterize\` with its defaults on every model of $shown, measured against"
    echo "the model's mesh (\`--mesh NAME.off\`, used for measuring only). Flipped triangles are mesh"
    echo "triangles whose orientation the map reverses; folded surfels fail the one fold test the"
    echo "pipeline judges by; distortion is of the mesh triangles (angle in degrees, area ratio ≥ 1)."
    echo
    echo "Program: $("$surfeltex" --version 2>/dev/null | head -1); machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) before the runs."
    echo
    scripts/measure-models.sh "$surfeltex" "$dir"
    echo
    echo "Load average after the runs: $(cut -d' ' -f1-3 /proc/loadavg)."
  } >"$tmp"
  mv "$tmp" "$out"
  echo "results: wrote $out"
}

mkdir -p docs/results
if wanted models; then
  models_page "Parameterization of the bundled models" tests/data/models docs/results/models.md
  if [[ -n ${EXTRA_MODELS:-} ]]; then
    models_page "${EXTRA_TITLE:-Parameterization of the models in $(basename "$EXTRA_MODELS")}" "$EXTRA_MODELS" docs/results/models-extra.md
  fi
fi
if wanted sfl2text; then scripts/bench-sfl2text.sh "$build"; fi
if wanted frame; then scripts/measure-frame.sh "$build"; fi
if wanted viewer; then
  scripts/viewer-benchmark.sh "$build/bin/surfeltex-viewer"
fi
for bench in scripts/bench-*.sh; do
  name=$(basename "$bench" .sh)
  name=${name#bench-}
  [[ $name == sfl2text ]] && continue
  if wanted "$name"; then "$bench" "$build"; fi
done
