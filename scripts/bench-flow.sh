#!/usr/bin/env bash
# The level-set flow as users run it: one run of tests/bench/levelset_pipeline_bench's sphere
# cases (RUNS repetitions, default 3, every case in the same process, so all ratios come from
# one run), their medians, and the done-when figures of the flow: `surfeltex evolve`'s
# defaults (curvature flow, TVD-RK2, topology preserved, 20 k tracked surfels) against the
# library alone and OpenVDB (when the bench was built with -DSURFELTEX_BENCH_OPENVDB=ON) per
# active voxel-step from h = 1/64 to 1/512, the radius errors of the shrinking and the
# expanding sphere, seconds per step at 1 M tracked surfels. Prints a Markdown report and
# writes it to docs/results/levelset-flow.md (RESULTS=path to write elsewhere, RESULTS=- to
# only print; FILTER=regex to run only some cases, for a check of the script; BENCH_JSON=file
# to write the report of a run already made from its JSON output).
# Usage: scripts/bench-flow.sh [BUILD_DIR]     (default build; Release with the bench)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${RUNS:-3}
results=${RESULTS:-docs/results/levelset-flow.md}
bench=$build/tests/bench/levelset_pipeline_bench
[[ -x $bench ]] || { echo "bench-flow: $bench not found (build with SURFELTEX_BUILD_BENCH=ON first)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
if [[ -n ${BENCH_JSON:-} ]]; then
  # The report of a run already made (its JSON output; a run stopped before its end lists the
  # cases it finished, and the others show as "-").
  python3 - "$BENCH_JSON" "$work/bench.json" <<'PY'
import json, sys
text = open(sys.argv[1]).read().rstrip()
try:
    json.loads(text)
except json.JSONDecodeError:
    text = text.rstrip(",").rsplit("}", 1)[0] + "}]}"  # close the list of a stopped run
    open(sys.argv[2] + ".stopped", "w").close()
open(sys.argv[2], "w").write(text)
PY
  load_before="unknown"
else
  OMP_WAIT_POLICY=PASSIVE "$bench" --benchmark_filter="${FILTER:-Sphere|TrackMillionSurfels}" \
    --benchmark_repetitions="$runs" --benchmark_report_aggregates_only=false \
    --benchmark_out="$work/bench.json" --benchmark_out_format=json >"$work/bench.txt"
fi
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

report=$(python3 - "$work/bench.json" "$runs" "$load_before" "$load_after" \
  "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" <<'PY'
import json, statistics, sys
data = json.load(open(sys.argv[1]))
runs, load_before, load_after, commit = sys.argv[2:6]
cases = {}  # run_name -> list of per-repetition counters
for b in data["benchmarks"]:
    if b.get("run_type") != "iteration":
        continue
    if b.get("error_occurred"):
        sys.exit(f"bench-flow: {b['run_name']} failed its checks: {b.get('error_message')}")
    cases.setdefault(b["run_name"].split("/iterations")[0], []).append(b)

def med(name, counter):
    rows = cases.get(name)
    if not rows:
        return None
    return statistics.median(float(r[counter]) for r in rows)

def fmt(v, spec):
    return "-" if v is None else format(v, spec)

def pct(v):
    return "-" if v is None else f"{100 * v:.4f} %"

def met(ok):
    return "met" if ok else "not met"

out = []
p = out.append
ctx = data.get("context", {})
p("# The level-set flow as users run it: cost and accuracy")
p("")
p("Written by `scripts/bench-flow.sh` from one run of `tests/bench/levelset_pipeline_bench` (do not")
p(f"edit by hand): {runs} repetitions of every case in one process, figures are the medians of the")
p("repetitions, ratios are taken between medians of that run.")
p("")
p(f"Machine: {ctx.get('num_cpus')} cores at {ctx.get('mhz_per_cpu')} MHz; load average {load_before} before and")
p(f"{load_after} after the run (other work shares the machine, so wall-clock figures can be several")
p("times the CPU figures; the CPU figure, all threads' CPU time over the evolution, is the one")
p("that other jobs disturb least). Commit: " + commit + ".")
p("")
p("Cases: a sphere R0 = 0.5 of 20 000 surfels; `surfeltex evolve --resolution N` with its defaults")
p("(curvature flow b = 1, TVD-RK2, topology preserved, every surfel tracked, on-demand")
p("reinitialisation) to t = 0.00125 at N <= 128 (R^2 = R0^2 - 4t) and 40 steps at N >= 256; the")
p("library alone on the same level set (EvolutionOptions' defaults, b = 1); OpenVDB 10's")
p("`LevelSetFilter::meanCurvature` on its own sphere of the same radius and voxel size to the")
p("same time (OpenVDB runs half as many steps: its step is two of ours). Threads: 2 everywhere.")
p("Google Benchmark's warning that its library was built as DEBUG is about Debian's build of")
p("the benchmark library, not the code measured (Release).")
p("")
p("## Cost per active voxel-step and radius error (shrinking sphere)")
p("")
p("| h | threads | steps | evolve CPU ns | evolve wall ns | library CPU ns | library wall ns | evolve / library (CPU) | OpenVDB CPU ns | OpenVDB / evolve | OpenVDB / library | radius error evolve (surfels) | evolve (zero crossings) | OpenVDB (zero crossings) |")
p("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for n in (64, 128, 256, 512):
    ev, lib, vdb = f"BM_EvolveShrinkingSphere/{n}/2", f"BM_LibraryShrinkingSphere/{n}/2/0", f"BM_OpenVdbShrinkingSphere/{n}/2"
    if ev not in cases and lib not in cases:
        continue
    e_cpu, l_cpu, v_cpu = med(ev, "cpu_ns_per_voxel_step"), med(lib, "cpu_ns_per_voxel_step"), med(vdb, "cpu_ns_per_voxel_step")
    ratio = fmt(e_cpu / l_cpu, ".2f") if e_cpu and l_cpu else "-"
    vratio = fmt(v_cpu / e_cpu, ".1f") if v_cpu and e_cpu else "-"
    lratio = fmt(v_cpu / l_cpu, ".1f") if v_cpu and l_cpu else "-"
    steps = med(ev, "steps") or med(lib, "steps")
    p(f"| 1/{n} | 2 | {fmt(steps, '.0f')} | {fmt(e_cpu, '.1f')} | {fmt(med(ev, 'ns_per_voxel_step'), '.1f')} | "
      f"{fmt(l_cpu, '.1f')} | {fmt(med(lib, 'ns_per_voxel_step'), '.1f')} | {ratio} | {fmt(v_cpu, '.1f')} | {vratio} | {lratio} | "
      f"{pct(med(ev, 'surfel_radius_error'))} | {pct(med(ev, 'crossing_radius_error'))} | {pct(med(vdb, 'crossing_radius_error'))} |")
lib_opts = "BM_LibraryShrinkingSphere/128/2/1"
if lib_opts in cases:
    p("")
    p(f"The library with the pipeline's evolution options (`EvolveOptions::default_evolution_options()`, no")
    p(f"surfels) at h = 1/128: {med(lib_opts, 'cpu_ns_per_voxel_step'):.1f} CPU ns per active voxel-step.")

p("")
p("## Tracked surfels (20 000, `--resolution 128`)")
p("")
p("| case | steps | mean radius error | spread (max - min) / R | unconverged | surfels kept |")
p("|---|---|---|---|---|---|")
spheres = [("shrinking, to t = 0.00125 (R = sqrt(R0^2 - 4t))", "BM_EvolveShrinkingSphere/128/2"),
           ("expanding, `--motion normal --speed 1 --time 0.1` (R = R0 + t)", "BM_EvolveExpandingSphere/128/2")]
for label, name in spheres:
    if name in cases:
        p(f"| {label} | {med(name, 'steps'):.0f} | {pct(med(name, 'surfel_radius_error'))} | "
          f"{pct(med(name, 'surfel_radius_spread'))} | {med(name, 'unconverged'):.0f} | {med(name, 'surfels'):.0f} of 20000 |")

million = "BM_TrackMillionSurfels/2"
p("")
p("## Done when (issue: the level-set flow as users run it)")
p("")
p("| target | measured | |")
p("|---|---|---|")
for label, name in spheres:
    if name in cases:
        e, s = med(name, "surfel_radius_error"), med(name, "surfel_radius_spread")
        ok = e < 5e-4 and s < 2e-3 and med(name, "unconverged") == 0 and med(name, "surfels") == 20000
        p(f"| {label.split(',')[0]} sphere: radius error < 0.05 %, spread < 0.2 %, all kept and converged | {pct(e)}, {pct(s)} | {met(ok)} |")
e128 = med("BM_EvolveShrinkingSphere/128/2", "cpu_ns_per_voxel_step")
if e128 is not None:
    p(f"| `surfeltex evolve` defaults <= 60 CPU ns per active voxel-step, 2 threads (h = 1/128) | {e128:.1f} | {met(e128 <= 60)} |")
e256, l256 = med("BM_EvolveShrinkingSphere/256/2", "cpu_ns_per_voxel_step"), med("BM_LibraryShrinkingSphere/256/2/0", "cpu_ns_per_voxel_step")
if e256 and l256:
    p(f"| evolve <= 2x the library at h = 1/256 | {e256 / l256:.2f}x ({e256:.1f} / {l256:.1f}) | {met(e256 <= 2 * l256)} |")
for n in (64, 128, 256):
    ev, vdb = med(f"BM_EvolveShrinkingSphere/{n}/2", "crossing_radius_error"), med(f"BM_OpenVdbShrinkingSphere/{n}/2", "crossing_radius_error")
    if ev is not None and vdb is not None:
        p(f"| radius error no worse than OpenVDB's, h = 1/{n} | {pct(ev)} vs {pct(vdb)} | {met(ev <= vdb)} |")
lib = [(n, med(f"BM_LibraryShrinkingSphere/{n}/2/0", "cpu_ns_per_voxel_step")) for n in (64, 128, 256, 512)]
lib = [(n, v) for n, v in lib if v is not None]
if len(lib) >= 2:
    lo, hi = min(v for _, v in lib), max(v for _, v in lib)
    p(f"| library band flat from h = 1/{lib[0][0]} to 1/{lib[-1][0]} (max / min <= 1.25) | " +
      ", ".join(f"{v:.1f}" for _, v in lib) + f" CPU ns (max / min {hi / lo:.2f}) | {met(hi / lo <= 1.25)} |")
if million in cases:
    sps = med(million, "seconds_per_step")
    cpu = med(million, "cpu_seconds_per_step")
    p(f"| 1 M tracked surfels <= 0.15 s per step, 2 threads | {sps:.3f} s wall ({cpu:.3f} s CPU) per step | {met(sps <= 0.15)} |")
print("\n".join(out))
PY
)
if [[ -e $work/bench.json.stopped ]]; then
  report+=$'\n\n'"The run was stopped before its end: the cases shown \"-\" or missing did not finish."
fi
echo "$report"
if [[ $results != "-" ]]; then
  mkdir -p "$(dirname "$results")"
  echo "$report" >"$results"
  echo "bench-flow: wrote $results" >&2
fi
