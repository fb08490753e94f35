#!/usr/bin/env bash
# Renders the images of docs/viewer.md with `surfeltex-viewer --screenshot`:
#  viewer-star-before.png, viewer-star-after.png: data/models/star.sfl as read, and mapped with
#    data/textures/earth.jpg through five anchors on its spikes' tips, the front half of the
#    globe (longitudes -90..90) over the front of the star (surfeltex map);
#  viewer-bunny-{exact,blended,drag}.png: the three splat modes (drag: fast splats at the coarsest
#    level of detail) on the Stanford bunny of $SURFELTEX_EXTRA_MODELS/bunny.xyzn (37 706 surfels)
#    when that folder has it, else on tests/data/models/bunny_coarse.xyzn.
# Usage: scripts/viewer-screenshots.sh [BUILD_DIR]   (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
viewer=$build/bin/surfeltex-viewer
cli=$build/tools/surfeltex/surfeltex
for exe in "$viewer" "$cli"; do
  [[ -x "$exe" ]] || { echo "viewer-screenshots: $exe not found (build first)" >&2; exit 1; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shot() { xvfb-run -a -s "-screen 0 1280x1024x24" "$viewer" "$@" 2>/dev/null; }

shot data/models/star.sfl --screenshot docs/images/viewer-star-before.png --size 640x480
# Anchors on the tips of the left, right, top, bottom and front spikes (the surfels of
# extreme x, y, z; star.xyzn lists the surfels in the order of star.sfl).
python3 - data/models/star.xyzn >"$work/anchors.json" <<'PY'
import json, sys
points = [list(map(float, line.split()[:3])) for line in open(sys.argv[1]) if line.strip() and not line.startswith("#")]
def extreme(axis, sign):
    return max(range(len(points)), key=lambda i: sign * points[i][axis])
tips = [(extreme(0, -1), [0.25, 0.5]), (extreme(0, 1), [0.75, 0.5]), (extreme(1, 1), [0.5, 0.1]),
        (extreme(1, -1), [0.5, 0.9]), (extreme(2, 1), [0.5, 0.5])]
print(json.dumps({"version": 1, "anchors": [{"surfel": i, "texture": 0, "uv": uv} for i, uv in tips]}, indent=1))
PY
"$cli" map data/models/star.sfl --texture 0=data/textures/earth.jpg --anchors "$work/anchors.json" \
  -o "$work/star.textured.sfl" --quiet
shot "$work/star.textured.sfl" --screenshot docs/images/viewer-star-after.png --size 640x480

bunny=tests/data/models/bunny_coarse.xyzn
if [[ -n "${SURFELTEX_EXTRA_MODELS:-}" && -f "$SURFELTEX_EXTRA_MODELS/bunny.xyzn" ]]; then
  bunny=$SURFELTEX_EXTRA_MODELS/bunny.xyzn
fi
for mode in exact blended; do
  shot "$bunny" --screenshot "docs/images/viewer-bunny-$mode.png" --size 400x300 --splats "$mode"
done
shot "$bunny" --screenshot docs/images/viewer-bunny-drag.png --size 400x300 --splats fast --level 0
echo "viewer-screenshots: wrote docs/images/viewer-{star-before,star-after,bunny-exact,bunny-blended,bunny-drag}.png from $bunny"
