#!/usr/bin/env bash
# Throughput and peak memory of sfl2text and text2sfl on a generated file of SURFELS
# surfels (default 1,000,000: position, cubic-32 normal, radius, RGB colour, the layout
# text2sfl writes). Each mode runs RUNS times (default 5) with the page cache warm; the
# script prints a Markdown table (median wall-clock and CPU seconds, MB/s of input by
# both, peak RSS from /usr/bin/time) and writes it to docs/results/sfl2text.md
# (RESULTS=path to write elsewhere, RESULTS=- to only print).
# Usage: scripts/bench-sfl2text.sh [BUILD_DIR]     (default build; Release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${RUNS:-5}
surfels=${SURFELS:-1000000}
results=${RESULTS:-docs/results/sfl2text.md}
sfl2text=$build/tools/sfl2text/sfl2text
text2sfl=$build/tools/sfl2text/text2sfl
for exe in "$sfl2text" "$text2sfl" /usr/bin/time; do
  [[ -x $exe ]] || { echo "bench-sfl2text: $exe not found (build first; /usr/bin/time: scripts/install-deps.sh)" >&2; exit 2; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# A helix of surfels with normals and colours, as text, then as SFL.
awk -v n="$surfels" 'BEGIN {
  for (i = 0; i < n; ++i) {
    t = i * 0.001
    printf "%.7g %.7g %.7g %.6f %.6f 0 0.01 %d 128 255\n", cos(t), sin(t), t * 0.01, cos(t), sin(t), i % 256
  }
}' >"$work/m.xyzn"
"$text2sfl" "$work/m.xyzn" -o "$work/m.sfl"
xyzn_bytes=$(stat -c %s "$work/m.xyzn")
sfl_bytes=$(stat -c %s "$work/m.sfl")
cat "$work/m.xyzn" "$work/m.sfl" >/dev/null  # page cache warm

# Benchmarks verify what they time: the line counts of the text outputs.
check_lines() { # FILE EXPECTED WHAT
  local got
  got=$(wc -l <"$1")
  [[ $got -eq $2 ]] || { echo "bench-sfl2text: $3 wrote $got lines, expected $2" >&2; exit 1; }
}
"$sfl2text" --columns position "$work/m.sfl" -o "$work/check.txt"
check_lines "$work/check.txt" "$surfels" "--columns position"
"$sfl2text" --dump "$work/m.sfl" -o "$work/check.txt"
check_lines "$work/check.txt" $((surfels + 31)) "--dump"  # 30 header lines + END

rows=()
# measure NAME INPUT_BYTES TARGET_MBS RSS_LIMIT_RATIO REPS -- COMMAND...: RUNS runs of REPS
# invocations each (short commands need several for the 10 ms resolution of the timer),
# stdout to /dev/null; the figures are per invocation.
measure() {
  local name=$1 bytes=$2 target=$3 rss_ratio=$4 reps=$5
  shift 6
  local times=$work/times
  : >"$times"
  for ((r = 0; r < runs; ++r)); do
    /usr/bin/time -f "%e %U %S %M" -o "$work/t" \
      bash -c 'reps=$1; shift; for ((i = 0; i < reps; ++i)); do "$@" >/dev/null; done' _ "$reps" "$@"
    cat "$work/t" >>"$times"
  done
  rows+=("$(awk -v name="$name" -v bytes="$bytes" -v target="$target" -v ratio="$rss_ratio" -v reps="$reps" '
    { wall[NR] = $1 / reps; cpu[NR] = ($2 + $3) / reps; if ($4 > rss) rss = $4 }
    function median(a, n,   i, j, t) {
      for (i = 2; i <= n; ++i) for (j = i; j > 1 && a[j - 1] > a[j]; --j) { t = a[j]; a[j] = a[j - 1]; a[j - 1] = t }
      return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
    }
    END {
      w = median(wall, NR); c = median(cpu, NR); mb = bytes / 1e6
      ws = w > 0 ? mb / w : 0; cs = c > 0 ? mb / c : 0
      rss_mb = rss / 1024; rss_of = rss * 1024 / bytes
      speed = "-"
      if (target > 0) {
        by_wall = "not met"; if (ws >= target) by_wall = "met"
        by_cpu = "not met"; if (cs >= target) by_cpu = "met"
        speed = target " MB/s: " by_wall " (" by_cpu " by CPU)"
      }
      memory = "-"
      if (ratio > 0) {
        memory = "not met"; if (rss_of <= ratio) memory = "met"
        memory = memory " (limit " ratio "x)"
      }
      printf "| %s | %.1f | %.3f | %.0f | %.3f | %.0f | %.1f | %.2f | %s | %s |", name, mb, w, ws, c, cs, rss_mb, rss_of, speed, memory
    }' "$times")")
}

measure "text2sfl (xyzn text in, with fsync)" "$xyzn_bytes" 0 0 1 -- "$text2sfl" "$work/m.xyzn" -o "$work/o.sfl"
measure "sfl2text --info" "$sfl_bytes" 1000 0 10 -- "$sfl2text" --info "$work/m.sfl"
measure "sfl2text --columns position" "$sfl_bytes" 200 0 2 -- "$sfl2text" --columns position "$work/m.sfl"
measure "sfl2text --dump" "$sfl_bytes" 100 2 1 -- "$sfl2text" --dump "$work/m.sfl"
measure "sfl2text --dump -o FILE (with fsync)" "$sfl_bytes" 0 2 1 -- "$sfl2text" --dump "$work/m.sfl" -o "$work/d.txt"
measure "sfl2text IN POSITIONS NORMALS (with fsync)" "$sfl_bytes" 0 0 1 -- "$sfl2text" "$work/m.sfl" "$work/p.txt" "$work/n.txt"
measure "sfl2text --json" "$sfl_bytes" 0 0 1 -- "$sfl2text" --json "$work/m.sfl"

load=$(cut -d' ' -f1-3 /proc/loadavg)
cpu=$(awk -F': ' '/model name/ { print $2; exit }' /proc/cpuinfo)
table=$(
  echo "# sfl2text and text2sfl: throughput and memory"
  echo
  echo "Written by \`scripts/bench-sfl2text.sh\` from the runs below (do not edit by hand)."
  echo "Input: $surfels surfels generated as text ($((xyzn_bytes / 1000000)) MB), converted by text2sfl"
  echo "to SFL ($sfl_bytes bytes: position, cubic-32 normal, radius, colour; $((sfl_bytes / surfels))-byte records)."
  echo "Each mode ran $runs times with the page cache warm (short modes several invocations per"
  echo "run, figures per invocation), its text output to /dev/null unless a file is named;"
  echo "MB/s = input bytes / median seconds (wall clock, and CPU = user + sys)."
  echo "Peak RSS is the largest of the runs (\`/usr/bin/time\` %M)."
  echo
  echo "Machine: $(nproc) cores, $cpu; load average $load at the end of the runs"
  echo "(other work shares the machine: wall-clock figures can be several times the CPU figures)."
  echo "Commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)."
  echo
  echo "| mode | input MB | wall s (median) | MB/s wall | CPU s (median) | MB/s CPU | peak RSS MB | RSS / input | speed target | memory target |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
)
echo "$table"
if [[ $results != "-" ]]; then
  mkdir -p "$(dirname "$results")"
  echo "$table" >"$results"
  echo "bench-sfl2text: wrote $results" >&2
fi
