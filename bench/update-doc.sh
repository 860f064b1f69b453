#!/bin/sh
# Puts a tbn-bench run into doc/benchmarks.md: the text between the lines
# "<!-- bench:begin -->" and "<!-- bench:end -->" becomes the run's output,
# dated, as a code block. usage: update-doc.sh BENCH-OUTPUT DOC
set -eu
out=$1
doc=$2
[ -s "$out" ] || { echo "update-doc.sh: $out is empty" >&2; exit 1; }
grep -q '^<!-- bench:begin -->$' "$doc" && grep -q '^<!-- bench:end -->$' "$doc" ||
    { echo "update-doc.sh: $doc has no bench:begin/bench:end markers" >&2; exit 1; }
tmp="$doc.tmp.$$"
# Dated by when the run finished writing its output, not by now.
when=$(date -u -r "$out" '+%Y-%m-%d %H:%M UTC' 2>/dev/null || date -u '+%Y-%m-%d %H:%M UTC')
awk -v out="$out" -v date="$when" '
    /^<!-- bench:begin -->$/ {
        print; print ""; print "Measured " date " by `make bench`:"; print ""; print "```"
        while ((getline line < out) > 0) print line
        print "```"; print ""; skipping = 1; next
    }
    /^<!-- bench:end -->$/ { skipping = 0 }
    !skipping { print }
' "$doc" > "$tmp"
mv "$tmp" "$doc"
echo "updated $doc"
