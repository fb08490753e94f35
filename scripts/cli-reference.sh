#!/usr/bin/env bash
# Writes docs/cli.md, the command-line reference, from the programs' own --help, so the page
# always lists the options the programs have.
# Usage: scripts/cli-reference.sh [BUILD_DIR] [--check]
#   BUILD_DIR defaults to build; --check compares instead of writing and exits 1 when
#   docs/cli.md is not current (the cli_reference_doc test).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=build
check=0
for arg in "$@"; do
  case $arg in
    --check) check=1 ;;
    *) build=$arg ;;
  esac
done
[[ $build = /* ]] || build=$root/$build
surfeltex=$build/tools/surfeltex/surfeltex
sfl2text=$build/tools/sfl2text/sfl2text
text2sfl=$build/tools/sfl2text/text2sfl
for exe in "$surfeltex" "$sfl2text" "$text2sfl"; do
  [[ -x $exe ]] || { echo "cli-reference: $exe is not built" >&2; exit 1; }
done

# --help of a program, run under its bare name so the usage line reads as a user types it;
# defaults inside the checkout (the data folder) are shown relative to it, so the page is the
# same in every clone.
help_of() { # NAME EXE [ARGS...]
  local name=$1 exe=$2
  shift 2
  (exec -a "$name" "$exe" "$@" --help) | sed "s|$root/|<source>/|g"
}

page() {
  cat <<'HEAD'
# Command-line reference

Every program and subcommand with its options, as its `--help` prints them (this page is
written by `scripts/cli-reference.sh`; the `cli_reference_doc` test checks it is current).
Task pages: [parameterize](parameterize.md), [anchors](anchors.md), [map](map.md),
[render](render.md), [batch](batch.md),
[evolve](evolve.md), [sfl2text](sfl2text.md), [viewer](viewer.md).

Exit codes of every program: 0 success, 1 bad or unreadable input (or a failed write),
2 usage error.

HEAD
  echo "## surfeltex"
  echo
  echo '```text'
  help_of surfeltex "$surfeltex"
  echo '```'
  local commands
  commands=$(help_of surfeltex "$surfeltex" | awk '/^Subcommands:/ {on = 1; next} on && NF {print $1}')
  for command in $commands; do
    echo
    echo "### surfeltex $command"
    echo
    echo '```text'
    help_of surfeltex "$surfeltex" "$command"
    echo '```'
  done
  for tool in sfl2text text2sfl; do
    local exe=$sfl2text
    [[ $tool = text2sfl ]] && exe=$text2sfl
    echo
    echo "## $tool"
    echo
    echo '```text'
    help_of "$tool" "$exe"
    echo '```'
  done
}

out=$root/docs/cli.md
if ((check)); then
  if ! diff -u "$out" <(page) >&2; then
    echo "cli-reference: docs/cli.md is not current; run scripts/cli-reference.sh" >&2
    exit 1
  fi
else
  tmp=$(mktemp "$out.XXXXXX")
  trap 'rm -f "$tmp"' EXIT
  page >"$tmp"
  mv "$tmp" "$out"
  trap - EXIT
fi
