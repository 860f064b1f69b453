#!/bin/sh
# Builds the libFuzzer harnesses with clang (fuzzer, address and undefined
# sanitizers) from the library's sources and runs each for RUNS inputs,
# starting from the committed seed corpus (copied, so the tree stays clean).
# usage: make fuzz [FUZZ_RUNS=N] [FUZZ_SEED=S]; or, from a configured build
# folder, TBN_LIB_SOURCES="lib/a.c lib/b.c ..." tests/fuzz/run.sh [RUNS] [HARNESS...]
# (make passes the library's own source list, relative to the source folder).
# The seed is fixed (FUZZ_SEED, default 1) so that a run, CI's included, is
# repeatable: the same build explores the same inputs. FUZZ_SEED=0 lets
# libFuzzer pick a new seed each run, for exploration by hand.
set -eu
runs=${1:-200000}
seed=${FUZZ_SEED:-1}
[ $# -gt 0 ] && shift
src=${top_srcdir:-$(cd "$(dirname "$0")/../.." && pwd)}
build=${top_builddir:-.}
cc=${CLANG:-clang}
bin="$build/tests/fuzz/bin"
mkdir -p "$bin"
harnesses=${*:-tangents height encode sample texel bvh mip bake}
sources=
for f in ${TBN_LIB_SOURCES:?the list of library sources}; do
    case "$f" in *.c) sources="$sources $src/$f" ;; esac
done
for h in $harnesses; do
    # shellcheck disable=SC2086
    "$cc" -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
        -I"$build" -I"$src/include" -I"$src/lib" "$src/tests/fuzz/fuzz_$h.c" $sources -lm \
        -o "$bin/fuzz_$h"
    corpus=$(mktemp -d)
    cp "$src/tests/fuzz/corpus/$h/"* "$corpus/" 2>/dev/null || true
    echo "== fuzz_$h: $runs runs, seed $seed"
    "$bin/fuzz_$h" -seed="$seed" -runs="$runs" -max_len=4096 -timeout=20 -print_final_stats=1 "$corpus" 2>"$bin/fuzz_$h.log" ||
        { tail -40 "$bin/fuzz_$h.log"; rm -rf "$corpus"; exit 1; }
    grep -E '^(Done|stat::number_of_executed_units|stat::peak_rss_mb)' "$bin/fuzz_$h.log" || true
    rm -rf "$corpus"
done
