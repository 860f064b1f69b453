#!/bin/sh
# The command's own functions and globals are named cli_ (main apart), so
# that none can be taken for the library's tbn_ interface or collide with it.
set -eu
objects=$(ls "${top_builddir:-.}"/tools/tbn-*.o 2>/dev/null || true)
[ -n "$objects" ] || { echo "no tools/tbn-*.o (built without libpng): skipped"; exit 77; }
bad=$(nm -g --defined-only $objects | awk 'NF == 3 && $3 != "main" && $3 !~ /^cli_/ { print $3 }' | sort -u)
[ -z "$bad" ] || { echo "tool symbols without the cli_ prefix:"; echo "$bad"; exit 1; }
echo "every tool symbol starts with cli_"
