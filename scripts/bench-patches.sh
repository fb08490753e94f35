#!/usr/bin/env bash
# The two patch maps (sphere, surface) on igea's eye and cheek: `surfeltex map` with anchors
# laid out round a centre on the surface (4 anchors at the corners of a square of the
# centre's tangent plane, snapped to the surface), both modes, their angle and area distortion
# of the texture mapping (the stats JSON) and, for the eye, the aspect of the retina disc on
# the surface (sqrt of the ratio of the two larger principal variances of the surfels whose
# (u, v) lie in the disc). Writes docs/results/patches.md and renders the eye in both modes
# into docs/images/patch-eye-sphere.png and patch-eye-surface.png.
# Needs the models and textures, which the project does not ship:
#   PATCH_MODELS=folder with igea.sfl   PATCH_TEXTURES=folder with eye_retina.jpg, bricks.png
# Without them it says so and does nothing.
# Usage: scripts/bench-patches.sh [BUILD_DIR]   (a Release build; default build; KEEP=1 keeps the runs' files)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
models=${PATCH_MODELS:-}
textures=${PATCH_TEXTURES:-}
python=${PYTHON:-/usr/bin/python3}
if [[ -z $models || -z $textures || ! -f $models/igea.sfl ]]; then
  echo "bench-patches: PATCH_MODELS (igea.sfl) and PATCH_TEXTURES not given; skipped" >&2
  exit 0
fi
surfeltex=$build/tools/surfeltex/surfeltex
[[ -x $surfeltex ]] || { echo "bench-patches: $surfeltex not found (build first)" >&2; exit 2; }
work=$(mktemp -d)
[[ -n ${KEEP:-} ]] && echo "bench-patches: keeping $work" >&2 || trap 'rm -rf "$work"' EXIT
export PYTHONPATH=$build/tools/python OMP_WAIT_POLICY=PASSIVE

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$surfeltex" parameterize "$models/igea.sfl" -o "$work/igea.sfl" -q
# Anchors: centre (x, y) seen from the front (+z), half side of the square on the surface.
"$python" - "$work" <<'PY'
import json, sys
import numpy as np
import surfeltex
work = sys.argv[1]
cloud = surfeltex.read(work + "/igea.sfl")
p, n = cloud.positions, cloud.normals

def front_surfel(x, y):  # the surfel seen first from the front at (x, y)
    near = np.where(np.hypot(p[:, 0] - x, p[:, 1] - y) < 0.0015)[0]
    return int(near[np.argmax(p[near, 2])])

def square(x, y, half, uv_margin):
    c = front_surfel(x, y)
    normal = n[c] / np.linalg.norm(n[c])
    up = np.array([0.0, 1.0, 0.0]) - normal[1] * normal
    up /= np.linalg.norm(up)
    right = np.cross(up, normal)
    anchors = []
    for sr, su in ((-1, 1), (1, 1), (1, -1), (-1, -1)):  # v = 0 is the image's top row
        q = p[c] + half * (sr * right + su * up)
        s = int(np.argmin(np.linalg.norm(p - q, axis=1)))
        anchors.append({"surfel": s, "texture": 1,
                        "uv": [0.5 + sr * (0.5 + uv_margin), 0.5 - su * (0.5 + uv_margin)]})
    return anchors

patches = {"eye": square(-0.009, -0.004, 0.0065, 0.05), "cheek": square(-0.015, -0.016, 0.008, 0.0)}
for name, anchors in patches.items():
    for mode in ("sphere", "surface"):
        json.dump({"version": 1, "anchors": anchors, "patch_map": {"1": mode}},
                  open(f"{work}/{name}-{mode}.json", "w"), indent=1)
PY
for name in eye cheek; do
  image=$textures/eye_retina.jpg
  [[ $name == cheek ]] && image=$textures/bricks.png
  for mode in sphere surface; do
    "$surfeltex" map "$work/igea.sfl" --texture 0="$textures/bricks.png" --texture 1="$image" \
      --anchors "$work/$name-$mode.json" -o "$work/$name-$mode.sfl" --stats "$work/$name-$mode.json.stats" -q
  done
done
mkdir -p docs/images docs/results
for mode in sphere surface; do
  "$surfeltex" render "$work/eye-$mode.sfl" --view 0,5 --size 1000x1000 -o "$work/eye-$mode.png" -q
  oiiotool "$work/eye-$mode.png" --cut 360x360+240+360 -o "docs/images/patch-eye-$mode.png"
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

"$python" - "$work" "$load_before" "$load_after" "$("$surfeltex" --version 2>/dev/null | head -1)" >docs/results/patches.md.tmp <<'PY'
import json, sys
import numpy as np
import surfeltex
work, load_before, load_after, version = sys.argv[1:5]

def aspect_of_disc(path, radius=0.45):
    cloud = surfeltex.read(path)
    texture = (cloud.flags.astype(np.int64) >> 28) & 7
    inside = (texture == 1) & (np.hypot(cloud.uv[:, 0] - 0.5, cloud.uv[:, 1] - 0.5) < radius)
    q = cloud.positions[inside]
    variances = np.sort(np.linalg.eigvalsh(np.cov((q - q.mean(0)).T)))[::-1]
    return float(np.sqrt(variances[0] / variances[1])), int(inside.sum())

print("# Patch maps on igea: sphere and surface mode")
print()
print("Written by `scripts/bench-patches.sh` (do not edit by hand): igea parameterized with the")
print("defaults, a patch of texture 1 anchored by 4 anchors at the corners of a square of the centre's")
print("tangent plane (snapped to the surface), mapped with `--patch-map sphere` and `surface`. Distortion")
print("is of the texture mapping over the patch's graph triangles (angle in degrees, area ratio >= 1;")
print("from the stats JSON, `mapping.patches`); the disc aspect is that of the surfels whose (u, v) lie")
print("within 0.45 of the eye image's centre (its retina disc), 1 for a circle.")
print()
print(f"Program: {version}; load average {load_before} before, {load_after} after the runs.")
print()
print("| patch | mode | used | surfels | margin | angle mean | angle p95 | area mean | area p95 | inverted | border shift max | disc aspect |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for name in ("eye", "cheek"):
    for mode in ("sphere", "surface"):
        s = json.load(open(f"{work}/{name}-{mode}.json.stats"))
        inputs = s["inputs"] if "inputs" in s else [s]
        r = inputs[0]["mapping"]["patches"]["1"]
        d = r["distortion"][mode]
        aspect = "%.3f (%d surfels)" % aspect_of_disc(f"{work}/{name}-{mode}.sfl") if name == "eye" else "-"
        print(f"| {name} | {mode} | {r['used']} | {r['surfels']} | {r['margin_surfels']} | "
              f"{d['angle_distortion_deg_mean']:.2f} | {d['angle_distortion_deg_p95']:.2f} | "
              f"{d['area_distortion_mean']:.3f} | {d['area_distortion_p95']:.3f} | {d['inverted']} | "
              f"{r['continuity']['border_shift_from_sphere_max']:.4f} | {aspect} |")
print()
print("The eye in both modes (`surfeltex render --view 0,5`, cropped):")
print()
print("| sphere | surface |")
print("|---|---|")
print("| ![sphere mode](../images/patch-eye-sphere.png) | ![surface mode](../images/patch-eye-surface.png) |")
PY
mv docs/results/patches.md.tmp docs/results/patches.md
echo "bench-patches: wrote docs/results/patches.md, docs/images/patch-eye-{sphere,surface}.png"
