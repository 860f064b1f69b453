#!/bin/sh
# Runs every bench once on tiny inputs so the benches cannot rot; a failed
# correctness check inside a bench fails this test. Under LeakSanitizer the
# peers' own leaks are suppressed (tests/lsan.supp); libtbn allocates nothing.
# Skipped (exit 77) in a tree configured with --disable-bench.
bench="${top_builddir:-.}/bench/tbn-bench"
[ -x "$bench" ] || { echo "tbn-bench is not built (--disable-bench): skipped"; exit 77; }
LSAN_OPTIONS="suppressions=${top_srcdir:-.}/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export LSAN_OPTIONS
exec "$bench" --quick
