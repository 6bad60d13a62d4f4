# Cross build for arm64 with Debian's cross compiler and the multiarch :arm64 development
# packages that scripts/setup-deps installs (docs/building.md):
#   scripts/build build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64-linux-gnu.cmake
# ctest in that tree runs the test programs under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR);
# binfmt_misc is not needed.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# qemu-user without -L: the program's /lib/ld-linux-aarch64.so.1 is the multiarch libc6:arm64's
# loader, which loads that package's libc. `-L /usr/aarch64-linux-gnu` would take the loader of
# the cross toolchain's libc6-arm64-cross, whose version differs from libc6:arm64's (2.36-8 and
# 2.36-9+deb12u15 in Debian 12), while the libraries it loads find libc in
# /lib/aarch64-linux-gnu: a loader and a libc of two versions disagree on their private data
# (the first pthread_create loops forever in the stack cache).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static)

# Find roots: the multiarch system itself (/, whose lib/aarch64-linux-gnu CMake searches
# through CMAKE_LIBRARY_ARCHITECTURE) and the unpacked libyaml-cpp-dev:arm64, which cannot be
# installed beside the amd64 one (it is not Multi-Arch: same in Debian 12; scripts/setup-deps
# unpacks it there). Programs (the compilers' helpers, python3, qemu) come from the host.
set(TCESTD_CROSS_OVERLAY /opt/tcestd-cross/aarch64-linux-gnu
    CACHE PATH "The unpacked arm64 -dev packages that dpkg cannot install beside amd64's")
set(CMAKE_FIND_ROOT_PATH ${TCESTD_CROSS_OVERLAY} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config reads only the arm64 .pc files and the architecture-independent ones.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
unset(ENV{PKG_CONFIG_PATH})
