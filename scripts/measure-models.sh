#!/usr/bin/env bash
# Parameterizes every closed genus-0 model of a folder (.xyzn surfels beside their .off) with
# `surfeltex parameterize`, measures it against the model's .off (flipped triangles,
# distortion) and prints one Markdown table row per model with the time per stage.
# Usage: scripts/measure-models.sh [SURFELTEX] [MODELS_DIR] [-- extra parameterize options]
# MODELS_DIR defaults to the bundled tests/data/models.
# Env: OUT (work folder, default a temporary one), MODELS (space-separated names to restrict;
# default every NAME.xyzn of MODELS_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
exe=build/tools/surfeltex/surfeltex
dir=tests/data/models
if (($#)) && [[ "$1" != "--" ]]; then exe=$1; shift; fi
if (($#)) && [[ "$1" != "--" ]]; then dir=$1; shift; fi
if (($#)) && [[ "$1" == "--" ]]; then shift; fi
extra=("$@")
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
models=${MODELS:-$(for f in "$dir"/*.xyzn; do basename "$f" .xyzn; done)}
echo "| model | surfels | mapped | coincident | flipped triangles | folded surfels | folded before -> after repair (moved) | fallbacks: folded | projection kept | evolve steps (star-shaped) | sdf s | evolve s | projection s | repair s | quality s | total s | angle dist. mean / p95 (deg) | area dist. mean / p95 |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for m in $models; do
  stats="$out/$m.json"
  if ! "$exe" parameterize -q "$dir/$m.xyzn" -o "$out/$m.param.sfl" --mesh "$dir/$m.off" --stats "$stats" \
       "${extra[@]}" >"$out/$m.log" 2>&1; then
    echo "| $m | failed: $(tail -1 "$out/$m.log") |"
    continue
  fi
  python3 - "$stats" "$m" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["inputs"][0]
p = r.get("parameterization", {}); q = r.get("quality", {}); mesh = q.get("mesh", {}); sec = r.get("seconds", {})
rep = p.get("repair", {})
total = sum(v for k, v in sec.items() if k != "write")
def outcome(f):
    if "folded" not in f: return "failed"
    return f"{f['folded']}" + (f" ({f['coincident']} coincident)" if f.get("coincident") else "")
fallbacks = ", ".join(f"{name} {outcome(p[name + '_fallback'])}" for name in ("tutte", "hierarchical", "harmonic")
                      if name + "_fallback" in p) or "-"
notes = [f"{mesh[k]} {k}" for k in ("collapsed", "degenerate") if mesh.get(k)]
degenerate = f" ({', '.join(notes)})" if notes else ""
star = "yes" if p.get("stop_reached", p.get("star_fraction_after", 0) >= 1.0) else "no"
print(f"| {sys.argv[2]} | {q.get('surfels')} | {q.get('mapped')} | {q.get('coincident')} | {mesh.get('flipped')} / {mesh.get('triangles')}{degenerate} | "
      f"{q.get('folded')} | {rep.get('folded_before', '-')} -> {rep.get('folded_after', '-')} ({rep.get('moved', 0)}) | "
      f"{fallbacks} | {p.get('projection')} | "
      f"{p.get('steps', 0)} ({star}) | {p.get('seconds_sdf', 0):.2f} | {p.get('seconds_evolve', 0):.2f} | "
      f"{p.get('seconds_projection', 0):.2f} | {rep.get('seconds', 0):.2f} | {sec.get('quality', 0):.2f} | {total:.2f} | "
      f"{mesh.get('angle_distortion_deg_mean', 0):.2f} / {mesh.get('angle_distortion_deg_p95', 0):.2f} | "
      f"{mesh.get('area_distortion_mean', 0):.3f} / {mesh.get('area_distortion_p95', 0):.3f} |")
PY
done
