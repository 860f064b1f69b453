#!/bin/sh
# Writes tests/data/mikk_reference.txt from genTangSpaceDefault of the
# reference mikktspace.c. DIR is a checkout of the public reference repository
# (mikktspace.c and mikktspace.h); nothing of it is copied into this tree: it
# is compiled in a temporary folder, run once and deleted.
#
#   tests/oracle/mikk_reference.sh DIR [OUT]
#
# The commit named in the file's header comes from DIR's git metadata, or from
# MIKK_COMMIT when DIR is an export without it.
set -eu
if [ $# -lt 1 ] || [ ! -f "$1/mikktspace.c" ] || [ ! -f "$1/mikktspace.h" ]; then
	echo "usage: $0 DIR [OUT]   (DIR holds mikktspace.c and mikktspace.h)" >&2
	exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
ref=$(cd "$1" && pwd)
out=${2:-$(cd "$here/.." && pwd)/data/mikk_reference.txt}
# Only DIR's own repository counts, not one that DIR happens to lie inside.
commit=${MIKK_COMMIT:-}
if [ -z "$commit" ] && [ "$(git -C "$ref" rev-parse --show-toplevel 2>/dev/null)" = "$ref" ]; then
	commit=$(git -C "$ref" rev-parse HEAD)
fi
commit=${commit:-unknown}
cc=${CC:-cc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
# -ffp-contract=off: no fused multiply-add, so the vectors are the reference's
# own float arithmetic on any machine, as libtbn is built.
"$cc" -std=c11 -O2 -ffp-contract=off -I"$ref" -o "$tmp/mikk_reference" \
	"$here/mikk_reference.c" "$ref/mikktspace.c" -lm
"$tmp/mikk_reference" "$out" "$commit"
