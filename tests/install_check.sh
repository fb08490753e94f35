#!/usr/bin/env bash
# `cmake --install` gives programs that run from the prefix alone: the command-line tools,
# and the viewer with its shared libraries and the texture-mapping plug-in found.
# Usage: tests/install_check.sh BUILD_DIR
set -euo pipefail
build=$1
prefix=$(mktemp -d "${TMPDIR:-/tmp}/surfeltex_install_$$.XXXXXX")
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
for tool in surfeltex sfl2text text2sfl; do
  "$prefix/bin/$tool" --help >/dev/null || { echo "installed $tool does not run" >&2; exit 1; }
done
# On the display the tests run under (scripts/test.sh starts a virtual X server); without one,
# Qt's offscreen platform, whose screen object LeakSanitizer reports as leaked (Qt's, not ours).
platform=()
if [[ -z ${DISPLAY:-} ]]; then
  platform=(env QT_QPA_PLATFORM=offscreen ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0")
fi
plugins=$(cd "$prefix" && XDG_RUNTIME_DIR="$prefix" "${platform[@]}" "$prefix/bin/surfeltex-viewer" --list-plugins 2>&1) ||
  { echo "installed surfeltex-viewer does not run: $plugins" >&2; exit 1; }
grep -q "^loaded .*Texture Mapping.*$prefix/lib/surfeltex/plugins/" <<<"$plugins" ||
  { echo "installed viewer did not load the texture-mapping plug-in from the prefix: $plugins" >&2; exit 1; }
echo "install_check: the installed programs run and the viewer loads its plug-in"
