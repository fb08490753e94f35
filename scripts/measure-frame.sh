#!/usr/bin/env bash
# Where the default frame puts the poles and the seam on a head (igea, facing +Z): maps the
# model with `surfeltex run` and all defaults onto the numbered UV grid, renders it from the
# front and the side into docs/images/, and writes docs/results/frame.md: the chosen pole and
# phi = 0 direction, and the angle of the nose tip and of the face around it from both poles and
# from the seam (the phi = 0 half meridian), beside the same figures in the fixed frame of old
# (pole +Z, phi = 0 along +X).
# Usage: scripts/measure-frame.sh [BUILD_DIR]   (a Release build; default build)
# Env: FRAME_MODEL, the head's SFL file (igea.sfl of the shared reference models; measuring
# only: without it the page is not regenerated), PYTHON (an interpreter with numpy, the one the module was built for;
# default /usr/bin/python3).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
surfeltex=$build/tools/surfeltex/surfeltex
model=${FRAME_MODEL:-}
[[ -n $model ]] || { echo "measure-frame: FRAME_MODEL not set (igea.sfl); skipped" >&2; exit 0; }
[[ -x $surfeltex ]] || { echo "measure-frame: $surfeltex not found (build first)" >&2; exit 1; }
[[ -f $model ]] || { echo "measure-frame: $model not found (set FRAME_MODEL); skipped" >&2; exit 0; }
name=$(basename "$model" .sfl)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$surfeltex" run -q "$model" --texture 0=tests/data/textures/uv_grid_numbered.png -o "$work/$name.sfl" \
  --stats "$work/stats.json"
mkdir -p docs/images docs/results
"$surfeltex" render -q "$work/$name.sfl" --view front --size 600x600 -o "docs/images/$name-frame-front.png"
"$surfeltex" render -q "$work/$name.sfl" --view right --size 600x600 -o "docs/images/$name-frame-side.png"
out=docs/results/frame.md
tmp=$(mktemp "$out.XXXXXX")
PYTHONPATH=$build/tools/python "${PYTHON:-/usr/bin/python3}" - "$work/$name.sfl" "$work/stats.json" "$name" >"$tmp" <<'PY'
import json, math, sys
import numpy as np
import surfeltex

path, stats_path, name = sys.argv[1:]
cloud = surfeltex.read(path)
p = np.asarray(cloud.positions)
tp = np.asarray(cloud.theta_phi)  # world frame: theta from +Z, phi from +X towards +Y
d = np.stack([np.sin(tp[:, 0]) * np.cos(tp[:, 1]), np.sin(tp[:, 0]) * np.sin(tp[:, 1]), np.cos(tp[:, 0])], axis=1)
stats = json.load(open(stats_path))["inputs"][0]["parameterization"]
pole, zero = np.array(stats["pole"]), np.array(stats["zero"])

def from_poles_and_seam(d, pole, zero):
    """Degrees from the nearer pole and from the phi = 0 half meridian, per direction."""
    y = np.cross(pole, zero)
    cz, cx, cy = d @ pole, d @ zero, d @ y
    theta = np.arctan2(np.hypot(cx, cy), cz)
    phi = np.arctan2(cy, cx)
    poles = np.minimum(theta, math.pi - theta)
    seam = np.where(np.cos(phi) > 0, np.arcsin(np.clip(np.sin(theta) * np.abs(np.sin(phi)), 0, 1)), poles)
    return np.degrees(poles), np.degrees(seam)

# Regions by position: the nose tip is the surfel furthest towards +Z; the face, the surfels in
# front (within a quarter of the depth of the tip) and within a quarter of the width and height
# of it; the eyes, those of the face above the tip.
low, high = p.min(axis=0), p.max(axis=0)
size = high - low
tip = int(np.argmax(p[:, 2]))
face = (p[:, 2] > high[2] - 0.25 * size[2]) & (np.abs(p[:, 0] - p[tip, 0]) < 0.25 * size[0]) & \
       (np.abs(p[:, 1] - p[tip, 1]) < 0.25 * size[1])
eyes = face & (p[:, 1] > p[tip, 1] + 0.05 * size[1])
regions = [("nose tip (surfel %d)" % tip, np.arange(len(p)) == tip), ("eyes (%d surfels)" % eyes.sum(), eyes),
           ("face (%d surfels)" % face.sum(), face)]
frames = [("automatic", pole, zero), ("fixed (+Z, +X)", np.array([0.0, 0, 1]), np.array([1.0, 0, 0]))]
auto = "automatic" if stats.get("pole_automatic") and stats.get("zero_automatic") else "given"

print("# Where the default frame puts the poles and the seam")
print()
print("Written by `scripts/results.sh` (`scripts/measure-frame.sh`; do not edit by hand): `surfeltex run`")
print(f"with all defaults on {name} ({len(p)} surfels), a head facing +Z. Angles in degrees from the")
print("nearer pole and from the seam (the phi = 0 half meridian), the smallest over each region (by")
print("position: the nose tip is the surfel furthest towards +Z; the face, the surfels within a quarter")
print("of the model's depth, width and height of it; the eyes, those of the face above the tip).")
print()
print(f"Frame chosen ({auto}): pole {pole[0]:.3f},{pole[1]:.3f},{pole[2]:.3f}; "
      f"phi = 0 {zero[0]:.3f},{zero[1]:.3f},{zero[2]:.3f}; projection kept: {stats['projection']}.")
print()
print("| region | frame | from the poles | from the seam |")
print("|---|---|---|---|")
for label, mask in regions:
    for frame, fp, fz in frames:
        poles, seam = from_poles_and_seam(d[mask], fp, fz)
        print(f"| {label} | {frame} | {poles.min():.1f} | {seam.min():.1f} |")
print()
print(f"Pictures: docs/images/{name}-frame-front.png (`--view front`) and {name}-frame-side.png (`--view right`).")
PY
mv "$tmp" "$out"
echo "measure-frame: wrote $out and docs/images/$name-frame-{front,side}.png"
