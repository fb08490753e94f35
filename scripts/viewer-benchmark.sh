#!/usr/bin/env bash
# Measures the viewer's interactive speed in a real window and writes docs/results/viewer.md:
# `surfeltex-viewer --sphere N --size WxH --benchmark-window` (a main window under a virtual X
# server, mouse moves every 8 ms for the drag), RUNS times on the machine as it is, then RUNS
# times beside one CPU-bound job (a shell busy loop) this script starts and stops. Each row
# gives the median over the runs and the load averages seen; the runs themselves are listed,
# and the off-screen figures of --benchmark-frames (per splat mode and level) follow. With
# TEXTURED_MODEL (a closed model file, e.g. igea.sfl) the textured splat mode is measured too:
# the model mapped with TEXTURED_IMAGE by `surfeltex run` (its default coordinates), then
# --benchmark-frames of it (the camera orbits a little each frame) with that image.
# Usage: scripts/viewer-benchmark.sh [VIEWER] [OUT.md]
# Env: SURFELS (default 500000), SIZE (1280x800), RUNS (3), DRAG_SECONDS (4), TEXTURED_MODEL,
#      TEXTURED_IMAGE (data/textures/uv_grid_numbered.png), SURFELTEX (build/tools/surfeltex/surfeltex).
set -euo pipefail
cd "$(dirname "$0")/.."
viewer=${1:-build/bin/surfeltex-viewer}
out=${2:-docs/results/viewer.md}
surfels=${SURFELS:-500000}
size=${SIZE:-1280x800}
runs=${RUNS:-3}
drag=${DRAG_SECONDS:-4}
[[ -x "$viewer" ]] || { echo "viewer-benchmark: $viewer not found (build first)" >&2; exit 1; }
work=$(mktemp -d)
busy=""
cleanup() {
  [[ -n "$busy" ]] && kill "$busy" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

run_set() { # NAME: RUNS runs into $work/NAME.txt
  local name=$1
  : >"$work/$name.txt"
  for ((r = 1; r <= runs; r++)); do
    xvfb-run -a -s "-screen 0 1280x1024x24" "$viewer" --sphere "$surfels" --size "$size" \
      --benchmark-window --drag-seconds "$drag" 2>/dev/null | grep '^benchmark-window ' >>"$work/$name.txt"
  done
}

run_set alone
sh -c 'while :; do :; done' &
busy=$!
run_set beside_job
kill "$busy"
wait "$busy" 2>/dev/null || true
busy=""

xvfb-run -a -s "-screen 0 1280x1024x24" "$viewer" --sphere "$surfels" --benchmark-frames 10 --size "$size" \
  2>/dev/null >"$work/offscreen.txt"
gl=$(head -1 "$work/offscreen.txt" | sed -e 's/.*per second (//' -e 's/):$//')
textured_model=${TEXTURED_MODEL:-}
textured_image=${TEXTURED_IMAGE:-data/textures/uv_grid_numbered.png}
if [[ -n $textured_model ]]; then
  "${SURFELTEX:-build/tools/surfeltex/surfeltex}" run -q "$textured_model" --texture 0="$textured_image" \
    -o "$work/textured.sfl"
  xvfb-run -a -s "-screen 0 1280x1024x24" "$viewer" "$work/textured.sfl" --texture 0="$textured_image" \
    --benchmark-frames 10 --size "$size" 2>/dev/null >"$work/textured.txt"
fi
python3 - "$work" "$out" "$surfels" "$size" "$runs" "$drag" "$gl" "$(nproc)" "$(basename "$textured_model")" \
  "$(basename "$textured_image")" <<'PY'
import os, statistics, sys
work, out, surfels, size, runs, drag, gl, cores, textured_model, textured_image = sys.argv[1:]
def runs_of(name):
    rows = []
    for line in open(f"{work}/{name}.txt"):
        rows.append(dict(kv.split("=", 1) for kv in line.split()[1:]))
    return rows
def med(rows, key):
    return statistics.median(float(r[key]) for r in rows)
lines = [
    "# Viewer speed",
    "",
    f"Written by `scripts/viewer-benchmark.sh`: `surfeltex-viewer --sphere {surfels} --size {size} "
    f"--benchmark-window --drag-seconds {drag}`, {runs} runs each, under Xvfb with {gl}, {cores} cores.",
    "A main window of that size is shown; a drag sends a mouse move every 8 ms for "
    f"{drag} s (fps: the median frame interval after the first half second, splats: the median "
    "splats of those frames); after the release, the time until the full-quality (blended) frame "
    "is on screen, and the longest the event loop went without a turn meanwhile (input waits at "
    "most that long). The load averages (1 minute) are /proc/loadavg before and after each run: "
    "other work on the machine counts in them.",
    "",
    "| condition | load average (1 min) | fps while dragging | splats drawn while dragging | full frame after the release | longest event-loop stall |",
    "|---|---|---|---|---|---|",
]
for name, label in (("alone", "no job started"), ("beside_job", "beside one CPU-bound job")):
    rows = runs_of(name)
    if not rows:
        lines.append(f"| {label} | no runs | | | | |")
        continue
    loads = [float(r["load_before"]) for r in rows] + [float(r["load_after"]) for r in rows]
    lines.append(f"| {label} | {min(loads):.2f}–{max(loads):.2f} | {med(rows, 'fps'):.1f} | "
                 f"{med(rows, 'splats'):.0f} | {med(rows, 'full_ms'):.0f} ms | {med(rows, 'stall_ms'):.0f} ms |")
lines += ["", "Runs:", ""]
for name in ("alone", "beside_job"):
    for r in runs_of(name):
        lines.append(f"- {name}: fps {r['fps']}, splats {r['splats']}, full frame {r['full_ms']} ms, "
                     f"stall {r['stall_ms']} ms, load {r['load_before']} -> {r['load_after']}")
lines += ["", "Off screen (`--benchmark-frames 10`, no job started; median frames per second of "
          "10 frames, `glFinish` after each):", "", "```"]
lines += [line.rstrip() for line in open(f"{work}/offscreen.txt")]
lines += ["```"]
if textured_model and os.path.exists(f"{work}/textured.txt"):
    lines += ["", f"Textured splats: {textured_model} mapped with {textured_image} by `surfeltex run` "
              f"(default coordinates), `surfeltex-viewer {textured_model} --texture 0={textured_image} "
              f"--benchmark-frames 10 --size {size}` (the camera orbits a little each frame; the "
              "`textured` row is the still frame of Textured Splats, the others as above):", "", "```"]
    lines += [line.rstrip() for line in open(f"{work}/textured.txt")]
    lines += ["```"]
open(out, "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
