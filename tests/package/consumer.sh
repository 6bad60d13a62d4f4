#!/usr/bin/env bash
# The libraries as another project uses them: `cmake --install` into a staging root (DESTDIR),
# then a small CMake project (tests/package/consumer) built with find_package(tcestd) against
# that root, and the same source compiled with `pkg-config --cflags --libs tcestd`; both run.
# usage: consumer.sh BUILD_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
DESTDIR=$work/stage cmake --install "$build" >/dev/null
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")
root=$work/stage$prefix
# The libraries of a sanitizer build (TCESTD_SANITIZE) are instrumented: a program that links
# them links the sanitizers' runtimes too, as a user of such a build would.
san=()
grep -q '^TCESTD_SANITIZE:BOOL=ON' "$build/CMakeCache.txt" && san=(-fsanitize=address,undefined)
for f in "$libdir/libtcestd_can.a" "$libdir/libtcestd_estimators.a" "$libdir/cmake/tcestd/tcestdConfig.cmake" \
         "$libdir/pkgconfig/tcestd.pc" include/tcestd/can/dbc.hpp include/tcestd/estimators/pipeline.hpp; do
  [ -e "$root/$f" ] || fail "not installed: $prefix/$f"
done
# The socket's header goes with tcestd::can_socket, which is not installed.
[ ! -e "$root/include/tcestd/can/socketcan.hpp" ] || fail "socketcan.hpp installed without its library"

cmake -S "$here/consumer" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$root" \
  -DCMAKE_EXE_LINKER_FLAGS="${san[*]}" >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; fail "find_package(tcestd) against the staging root"; }
grep -q "$root" "$work/cmake/CMakeCache.txt" || fail "tcestd not found under the staging root"
cmake --build "$work/cmake" >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "CMake consumer build"; }
"$work/cmake/consumer" || fail "CMake consumer run"
# A version the package is not (0.x: only the same minor version matches) is refused.
sed 's/find_package(tcestd 0.1 REQUIRED)/find_package(tcestd 9.0 REQUIRED)/' \
  "$here/consumer/CMakeLists.txt" >"$work/CMakeLists.txt"
cp "$here/consumer/main.cpp" "$work/"
cmake -S "$work" -B "$work/cmake-9" -DCMAKE_PREFIX_PATH="$root" >/dev/null 2>&1 &&
  fail "find_package(tcestd 9.0) accepted version $(sed -n 's/.*VERSION \([0-9.]*\).*/\1/p' "$here/../../CMakeLists.txt")"

export PKG_CONFIG_PATH=$root/$libdir/pkgconfig
pkg-config --exists tcestd || fail "pkg-config finds no tcestd"
# shellcheck disable=SC2046
${CXX:-c++} -std=c++20 "${san[@]}" -o "$work/pc-consumer" "$here/consumer/main.cpp" $(pkg-config --cflags --libs tcestd) ||
  fail "pkg-config consumer build"
"$work/pc-consumer" || fail "pkg-config consumer run"
echo "consumer: find_package(tcestd) and pkg-config tcestd build and run against the installed tree"
