#!/usr/bin/env bash
# run_fuzzer.sh BINARY SECONDS [SEEDS]: runs the libFuzzer binary for SECONDS seconds, seeded
# with the files of the folder SEEDS (tests/fuzz/seeds/ply, ...), by default the golden SFL
# files (tests/data/sfl and the small models of tests/data/models-sfl).
# Exits non-zero when the fuzzer finds a crash, a sanitizer report, a leak or a timeout.
set -euo pipefail
if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: $0 BINARY SECONDS [SEEDS]" >&2
  exit 2
fi
binary=$1
seconds=$2
here=$(cd "$(dirname "$0")" && pwd)
data=$here/../data
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus" "$work/artifacts"
if [[ $# -eq 3 ]]; then
  seeds=("$3"/*)
else
  seeds=("$data"/sfl/*.sfl "$data"/models-sfl/*.sfl)
fi
for f in "${seeds[@]}"; do
  [[ -f $f ]] || continue
  if (($(stat -c %s "$f") <= 70000)); then cp "$f" "$work/corpus/"; fi
done
echo "fuzzing $(basename "$binary") for ${seconds}s with $(ls "$work/corpus" | wc -l) seed files"
status=0
export LSAN_OPTIONS="suppressions=$here/lsan_suppressions.txt${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
"$binary" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=16384 \
  -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$work/corpus" || status=$?
if compgen -G "$work/artifacts/*" >/dev/null; then
  mkdir -p "$here/../../build-fuzz-findings"
  cp "$work"/artifacts/* "$here/../../build-fuzz-findings/" || true
  echo "fuzzer findings copied to build-fuzz-findings/" >&2
  exit 1
fi
exit $status
