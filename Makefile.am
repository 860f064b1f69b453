# One non-recursive Makefile for the library, its tests and its benches.
# Each module adds its own sources and tests in mk/<module>.am.
ACLOCAL_AMFLAGS = -I m4

AM_CPPFLAGS = -I$(top_srcdir)/include -I$(top_srcdir)/lib
AM_CFLAGS = $(STD_CFLAGS) $(WARN_CFLAGS)
AM_CXXFLAGS = $(WARN_CXXFLAGS)

lib_LTLIBRARIES = libtbn.la
bin_PROGRAMS =
noinst_LTLIBRARIES = libtbn_core.la
include_HEADERS = include/tbn.h
pkgconfig_DATA = tbn.pc
check_PROGRAMS =
noinst_PROGRAMS =
TESTS =
EXTRA_DIST = LICENSE NEWS README.md doc mk/README tests/data tests/oracle .ci/run
DISTCLEANFILES = tbn.pc

# The code lives in an uninstalled convenience library so that the tests can
# reach the internal tbni_* functions (the scalar references of the SIMD
# kernels among them); the installed library is the same objects with only the
# public tbn_* names exported.
libtbn_core_la_SOURCES = lib/internal.h lib/vec.h lib/simd.h lib/simd_generic.h lib/simd_sse2.h lib/simd_avx2.h lib/simd_avx512.h lib/status.c lib/basis.c lib/mesh.c lib/image.c lib/cpu.c
libtbn_core_la_CFLAGS = $(AM_CFLAGS) $(LIB_WARN_CFLAGS)
libtbn_core_la_LIBADD = $(LIBM)

libtbn_la_SOURCES =
libtbn_la_LIBADD = libtbn_core.la $(LIBM)
libtbn_la_LDFLAGS = -version-info $(TBN_LT_VERSION) -no-undefined -export-symbols-regex '^tbn_'

# Tests: one Check program per module; data is found through TBN_TEST_DATA so
# out-of-tree builds and distcheck work.
TEST_CFLAGS = $(AM_CFLAGS) $(CHECK_CFLAGS) -DTBN_TEST_DATA='"$(abs_top_srcdir)/tests/data"'
TEST_LDADD = libtbn_core.la $(CHECK_LIBS) $(LIBM)
# The script tests compile the docs' snippets with the build's own compiler
# and flags, so that they link against a sanitizer build's library too.
AM_TESTS_ENVIRONMENT = top_builddir='$(abs_top_builddir)'; top_srcdir='$(abs_top_srcdir)'; \
	CC='$(CC)'; TBN_TEST_CFLAGS='$(CFLAGS)'; TBN_TEST_LDFLAGS='$(LDFLAGS)'; \
	export top_builddir top_srcdir CC TBN_TEST_CFLAGS TBN_TEST_LDFLAGS;

check_PROGRAMS += tests/test_core tests/test_basis tests/header_c11
tests_test_core_SOURCES = tests/test_core.c tests/testutil.h
tests_test_core_CFLAGS = $(TEST_CFLAGS)
tests_test_core_LDADD = $(TEST_LDADD)
tests_test_basis_SOURCES = tests/test_basis.c tests/testutil.h
tests_test_basis_CFLAGS = $(TEST_CFLAGS)
tests_test_basis_LDADD = $(TEST_LDADD)
# The public header alone, as strict ISO C11 with every pedantic diagnostic an error.
tests_header_c11_SOURCES = tests/header_c11.c
tests_header_c11_CFLAGS = -std=c11 -pedantic-errors -Wall -Wextra -Werror
tests_header_c11_LDADD = libtbn.la
if HAVE_CXX
check_PROGRAMS += tests/header_cxx
tests_header_cxx_SOURCES = tests/header_cxx.cc
tests_header_cxx_CXXFLAGS = -std=c++11 -pedantic-errors -Wall -Wextra -Werror
tests_header_cxx_LDADD = libtbn.la
endif
TESTS += $(check_PROGRAMS) tests/exports.sh tests/bench-quick.sh
EXTRA_DIST += tests/exports.sh tests/bench-quick.sh tests/lsan.supp

# Without the Check framework the library and the command build and install,
# and make check says what is missing instead of failing to compile.
if !HAVE_CHECK
check-am: check-needs-the-check-framework
check-needs-the-check-framework:
	@echo "make check needs the Check framework (0.11 or later): install it, e.g." >&2
	@echo "  sudo apt-get install check      (Debian, Ubuntu)" >&2
	@echo "then run ./configure again." >&2
	@exit 1
endif

# Benchmarks: one program, built by make unless configure was given
# --disable-bench; never installed, never a test.
if ENABLE_BENCH
noinst_PROGRAMS += bench/tbn-bench
endif
bench_tbn_bench_SOURCES = bench/bench.h bench/bench_ctx.h bench/bench.c bench/main.c bench/bench_basis.c
bench_tbn_bench_CFLAGS = $(AM_CFLAGS) -DTBN_BENCH_CFLAGS='"$(CFLAGS)"' -DTBN_BENCH_CC='"$(CC)"'
bench_tbn_bench_LDADD = libtbn_core.la $(LIBM)

# make bench: the whole suite, one table, in bench/last-run.txt (untracked).
# make bench-doc puts that table into doc/benchmarks.md, a separate step so
# that measuring never changes the tree.
if ENABLE_BENCH
bench: bench/tbn-bench$(EXEEXT)
	bench/tbn-bench$(EXEEXT) | tee bench/last-run.txt
	@echo "the table is in bench/last-run.txt; make bench-doc puts it into doc/benchmarks.md"
else
bench:
	@echo "tbn-bench is not built: run ./configure without --disable-bench" >&2
	@exit 1
endif
bench-doc:
	@test -s bench/last-run.txt || { echo "no bench/last-run.txt: run make bench first" >&2; exit 1; }
	$(SHELL) $(srcdir)/bench/update-doc.sh bench/last-run.txt $(srcdir)/doc/benchmarks.md
.PHONY: bench bench-doc check-needs-the-check-framework installcheck-tool libdir-check
EXTRA_DIST += bench/update-doc.sh
CLEANFILES = bench/last-run.txt

include mk/vertex.am
include mk/mikk.am
include mk/height.am
include mk/encode.am
include mk/frame.am
include mk/tool.am
include mk/harden.am
include mk/docs.am

# Bench-only peers: C++ adapters, linked into tbn-bench when configure found them.
if HAVE_MESHOPT
bench_tbn_bench_LDADD += -lmeshoptimizer
endif
if HAVE_NVTT
bench_tbn_bench_LDADD += -lnvtt
endif
if HAVE_EMBREE
bench_tbn_bench_LDADD += -lembree3
endif
if HAVE_ASSIMP
bench_tbn_bench_LDADD += $(ASSIMP_LIBS)
endif
include mk/texel.am
include mk/bvh.am
include mk/mip.am
include mk/bake.am

# The CMake package: lib/cmake/tbn/tbnConfig.cmake and its version file,
# written at install time so that they name the folders really installed to
# (also with make install prefix=...).
cmakedir = $(libdir)/cmake/tbn
# CI builds tests/cmake against an installed prefix.
EXTRA_DIST += cmake/tbnConfig.cmake.in cmake/tbnConfigVersion.cmake.in tests/cmake/CMakeLists.txt \
	tests/cmake/use_tbn.c
cmake_substitute = sed -e 's|@libdir[@]|$(libdir)|g' -e 's|@includedir[@]|$(includedir)|g' \
	-e 's|@PACKAGE_VERSION[@]|$(PACKAGE_VERSION)|g' -e 's|@SIZEOF_VOID_P[@]|$(SIZEOF_VOID_P)|g'
install-data-local:
	$(MKDIR_P) '$(DESTDIR)$(cmakedir)'
	$(cmake_substitute) $(srcdir)/cmake/tbnConfig.cmake.in > '$(DESTDIR)$(cmakedir)/tbnConfig.cmake'
	$(cmake_substitute) $(srcdir)/cmake/tbnConfigVersion.cmake.in > '$(DESTDIR)$(cmakedir)/tbnConfigVersion.cmake'
uninstall-local:
	rm -f '$(DESTDIR)$(cmakedir)/tbnConfig.cmake' '$(DESTDIR)$(cmakedir)/tbnConfigVersion.cmake'
	-rmdir '$(DESTDIR)$(cmakedir)' '$(DESTDIR)$(libdir)/cmake' 2>/dev/null

# libtool writes libdir into the library and the command when it links them.
# Re-running configure with another --prefix in a built tree, or make install
# prefix=..., changes libdir: this stamp holds the libdir they were linked
# for and changes with it, so that they are relinked instead of installing a
# command that looks for its library in the old place. It is checked on every
# make and rewritten only when libdir differs.
libdir.stamp: libdir-check
	@echo '$(libdir)' > $@.new; if cmp -s $@.new $@; then rm -f $@.new; else mv $@.new $@; fi
libdir-check:
EXTRA_libtbn_la_DEPENDENCIES = libdir.stamp
DISTCLEANFILES += libdir.stamp
