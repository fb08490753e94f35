#!/usr/bin/env bash
# Fails when a tracked file outside docs/notes/ names a path beside the repository
# (the shared reference-data folder beside the checkout on development machines): a plain clone
# must build, test and run with nothing beside it.
set -euo pipefail
cd "$(dirname "$0")/.."
pattern='\.\./'shared
if git grep -n -E "$pattern" -- ':!docs/notes/'; then
  echo "standalone_check: the lines above point outside the repository" >&2
  exit 1
fi
echo "standalone_check: no path outside the repository"
