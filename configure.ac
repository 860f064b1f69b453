# libtbn: texture-mapping math for game and graphics engines.
AC_PREREQ([2.69])
AC_INIT([libtbn], [0.1.0], [], [libtbn])
AC_CONFIG_SRCDIR([include/tbn.h])
AC_CONFIG_AUX_DIR([build-aux])
AC_CONFIG_MACRO_DIR([m4])
AC_CONFIG_HEADERS([config.h])
AM_INIT_AUTOMAKE([1.14 foreign subdir-objects -Wall -Werror parallel-tests color-tests])
AM_SILENT_RULES([yes])
AM_PROG_AR
LT_INIT([shared static])

# Library interface version. Bump before a release, following libtool's rules
# (current:revision:age):
#   1. any source change since the last release:        revision += 1
#   2. any interface added, removed or changed:         current += 1, revision = 0
#   3. interfaces added (backwards compatible):         age += 1
#   4. interfaces removed or changed incompatibly:      age = 0
AC_SUBST([TBN_LT_VERSION], [0:0:0])

AC_PROG_CC
AS_IF([test "x$ac_cv_prog_cc_c11" = xno],
      [AC_MSG_ERROR([libtbn needs a C11 compiler])])
# The library is written to ISO C11: ask for it exactly, so that GNU extensions
# cannot creep in unnoticed.
TBN_CHECK_CFLAGS([STD_CFLAGS], [-std=c11])

AC_PROG_CXX
AC_LANG_PUSH([C++])
AC_COMPILE_IFELSE([AC_LANG_PROGRAM([[#include <cstddef>]], [[return 0;]])],
                  [tbn_have_cxx=yes], [tbn_have_cxx=no])
AC_LANG_POP([C++])
AM_CONDITIONAL([HAVE_CXX], [test "x$tbn_have_cxx" = xyes])

LT_LIB_M
AC_SUBST([LIBM])
# For the CMake package's version file: a consumer of another pointer size is
# refused.
AC_CHECK_SIZEOF([void *])
AC_SUBST([SIZEOF_VOID_P], [$ac_cv_sizeof_void_p])

# Warnings. Each flag is probed on its own so an older or other compiler keeps
# the ones it knows. -Wconversion and the prototype warnings are kept for the
# library only: the tests and benches are full of literal arithmetic where the
# implicit conversions are deliberate and the noise would hide real findings.
TBN_CHECK_CFLAGS([WARN_CFLAGS], [-Wall -Wextra -Wpedantic -Wshadow -Wpointer-arith dnl
 -Wcast-qual -Wwrite-strings -Wundef -Wvla -Wformat=2 -Wdouble-promotion dnl
 -Wstrict-prototypes -Wold-style-definition])
TBN_CHECK_CFLAGS([LIB_WARN_CFLAGS], [-Wconversion -Wmissing-prototypes -Wmissing-declarations])
AC_ARG_ENABLE([werror],
  [AS_HELP_STRING([--enable-werror], [treat compiler warnings as errors])],
  [], [enable_werror=no])
AS_IF([test "x$enable_werror" = xyes],
      [TBN_CHECK_CFLAGS([WARN_CFLAGS], [-Werror])])
AS_IF([test "x$enable_werror" = xyes], [WARN_CXXFLAGS="-Wall -Wextra -Wpedantic -Werror"],
      [WARN_CXXFLAGS="-Wall -Wextra -Wpedantic"])
AC_SUBST([WARN_CXXFLAGS])

# SIMD: the SSE2 kernels are the x86-64 baseline; AVX2 and AVX-512F kernels
# are compiled with target attributes and picked per call (lib/simd.h). There
# are no NEON kernels: AArch64 runs the scalar references. A --disable-simd
# build runs the scalar reference paths only.
AC_ARG_ENABLE([simd],
  [AS_HELP_STRING([--disable-simd], [build the scalar paths only])],
  [], [enable_simd=yes])
AS_IF([test "x$enable_simd" != xyes],
      [AC_DEFINE([TBN_NO_SIMD], [1], [Define to 1 to build the scalar reference paths only.])])

# Tests: the Check framework is needed by make check only, so that the
# library and the command build and install without it.
PKG_CHECK_MODULES([CHECK], [check >= 0.11.0], [tbn_have_check=yes], [tbn_have_check=no])
AS_IF([test "x$tbn_have_check" = xno],
      [AC_MSG_WARN([Check not found: make check will not run (apt-get install check)])])
AM_CONDITIONAL([HAVE_CHECK], [test "x$tbn_have_check" = xyes])
# Threads: for the tbn command's -j and the thread tests; the library itself
# uses none.
AX_PTHREAD_LITE

# The tbn command reads and writes PNG through libpng; without it the command
# is not built. The library never depends on it.
PKG_CHECK_MODULES([PNG], [libpng >= 1.6], [tbn_have_png=yes], [tbn_have_png=no])
AS_IF([test "x$tbn_have_png" = xno],
      [AC_MSG_WARN([libpng not found: the tbn command will not be built (apt-get install libpng-dev)])])
AM_CONDITIONAL([HAVE_PNG], [test "x$tbn_have_png" = xyes])

# The benchmarks: built by make unless --disable-bench, which also skips the
# search for the peers below, so that nothing links them.
AC_ARG_ENABLE([bench],
  [AS_HELP_STRING([--disable-bench], [do not build tbn-bench or look for its peers])],
  [], [enable_bench=yes])
AM_CONDITIONAL([ENABLE_BENCH], [test "x$enable_bench" != xno])

# Peers that tbn-bench compares against, found when installed and skipped
# cleanly when not. They are bench-only: the library never links them.
# Assimp is also how tbn space reads meshes, so it is looked for either way.
tbn_have_meshopt=no
tbn_have_nvtt=no
tbn_have_assimp=no
AS_IF([test "x$tbn_have_cxx" = xyes && test "x$enable_bench" != xno], [
  AC_LANG_PUSH([C++])
  tbn_save_LIBS=$LIBS
  LIBS="-lmeshoptimizer $tbn_save_LIBS"
  AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <meshoptimizer.h>]],
                   [[float v[4] = {0, 0, 1, 0}; signed char o[4];
                     meshopt_encodeFilterOct(o, 1, 4, 8, v);]])],
                 [tbn_have_meshopt=yes], [:])
  LIBS="-lnvtt $tbn_save_LIBS"
  AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <nvtt/nvtt.h>]],
                   [[nvtt::InputOptions in; in.setConvertToNormalMap(true);]])],
                 [tbn_have_nvtt=yes], [:])
  LIBS=$tbn_save_LIBS
  AC_LANG_POP([C++])
])
# Embree 3 (the ray-casting peer) has a C interface: looked for with the C
# compiler, linked into tbn-bench only.
tbn_have_embree=no
AS_IF([test "x$enable_bench" != xno], [
  tbn_save_LIBS=$LIBS
  LIBS="-lembree3 $tbn_save_LIBS"
  AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <embree3/rtcore.h>]],
                   [[RTCDevice d = rtcNewDevice("threads=1"); rtcReleaseDevice(d);]])],
                 [tbn_have_embree=yes], [:])
  LIBS=$tbn_save_LIBS
])
PKG_CHECK_MODULES([ASSIMP], [assimp], [tbn_found_assimp=yes], [tbn_found_assimp=no])
AM_CONDITIONAL([HAVE_ASSIMP_TOOL], [test "x$tbn_found_assimp" = xyes])
AS_IF([test "x$tbn_found_assimp" = xyes && test "x$tbn_have_cxx" = xyes && test "x$enable_bench" != xno],
      [tbn_have_assimp=yes])
AC_MSG_CHECKING([for meshoptimizer (bench peer)])
AC_MSG_RESULT([$tbn_have_meshopt])
AC_MSG_CHECKING([for Embree 3 (bench peer)])
AC_MSG_RESULT([$tbn_have_embree])
AC_MSG_CHECKING([for NVIDIA Texture Tools (bench peer)])
AC_MSG_RESULT([$tbn_have_nvtt])
AM_CONDITIONAL([HAVE_MESHOPT], [test "x$tbn_have_meshopt" = xyes])
AM_CONDITIONAL([HAVE_NVTT], [test "x$tbn_have_nvtt" = xyes])
AM_CONDITIONAL([HAVE_EMBREE], [test "x$tbn_have_embree" = xyes])
AM_CONDITIONAL([HAVE_ASSIMP], [test "x$tbn_have_assimp" = xyes])
AS_IF([test "x$tbn_have_meshopt" = xyes],
      [AC_DEFINE([TBN_HAVE_MESHOPT], [1], [Define to 1 to bench against meshoptimizer.])])
AS_IF([test "x$tbn_have_nvtt" = xyes],
      [AC_DEFINE([TBN_HAVE_NVTT], [1], [Define to 1 to bench against NVIDIA Texture Tools.])])
AS_IF([test "x$tbn_have_embree" = xyes],
      [AC_DEFINE([TBN_HAVE_EMBREE], [1], [Define to 1 to bench against Embree 3.])])
AS_IF([test "x$tbn_have_assimp" = xyes],
      [AC_DEFINE([TBN_HAVE_ASSIMP], [1], [Define to 1 to bench against Assimp.])])

# The reference mikktspace.c as a bench peer: not packaged anywhere, so the
# caller names a checkout of it. It is compiled into tbn-bench alone, never
# into the library.
AC_ARG_WITH([mikktspace],
  [AS_HELP_STRING([--with-mikktspace=DIR],
                  [bench tbn_mikk_tangents against the reference mikktspace.c and mikktspace.h in DIR
                   (compiled into tbn-bench only)])],
  [], [with_mikktspace=no])
tbn_have_mikktspace=no
AS_CASE([$with_mikktspace],
  [no|""], [],
  [yes], [AC_MSG_ERROR([--with-mikktspace needs the directory that holds mikktspace.c and mikktspace.h])],
  [AS_IF([test -f "$with_mikktspace/mikktspace.c" && test -f "$with_mikktspace/mikktspace.h"], [],
         [AC_MSG_ERROR([--with-mikktspace=$with_mikktspace: no mikktspace.c and mikktspace.h there])])
   MIKKTSPACE_DIR=`cd "$with_mikktspace" && pwd`
   tbn_have_mikktspace=yes
   AC_DEFINE([TBN_HAVE_MIKKTSPACE], [1], [Define to 1 to bench against the reference mikktspace.c.])])
AC_SUBST([MIKKTSPACE_DIR])
AM_CONDITIONAL([HAVE_MIKKTSPACE], [test "x$tbn_have_mikktspace" = xyes])

AC_SUBST([pkgconfigdir], ['${libdir}/pkgconfig'])
AC_CONFIG_FILES([Makefile tbn.pc])
AC_OUTPUT

AC_MSG_NOTICE([
  libtbn $PACKAGE_VERSION
  compiler:     $CC $STD_CFLAGS $CFLAGS
  warnings:     $WARN_CFLAGS $LIB_WARN_CFLAGS
  SIMD:         $enable_simd
  C++ tests:    $tbn_have_cxx
  tbn command:  $tbn_have_png (libpng), tbn space and bake $tbn_found_assimp (Assimp)
  make check:   $tbn_have_check (Check)
  bench:        $enable_bench
  bench peers:  meshoptimizer $tbn_have_meshopt, NVTT $tbn_have_nvtt, Embree $tbn_have_embree, Assimp $tbn_have_assimp, mikktspace.c $tbn_have_mikktspace
])
