cmake_minimum_required(VERSION 3.22)
project(tcestd VERSION 0.1.0 LANGUAGES CXX)

# Top-level detection (as spdlog does) so the libraries can be embedded in another build.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(TCESTD_MASTER_PROJECT ON)
else()
  set(TCESTD_MASTER_PROJECT OFF)
endif()

option(TCESTD_BUILD_TESTS "Build the Catch2 tests" ${TCESTD_MASTER_PROJECT})
option(TCESTD_BUILD_BENCH "Build the Google Benchmark programs" ${TCESTD_MASTER_PROJECT})
option(TCESTD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TCESTD_WERROR "Treat warnings as errors" OFF)
option(TCESTD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(TcestdWarnings)

# No fused multiply-add contraction, no fast-math: GCC contracts a*b+c into one FMA
# instruction on aarch64 by default, which rounds once where amd64 rounds twice, and the
# replay's output would differ between the two. With contraction off both round as the source
# says, and the replay of the bundled drive is byte-identical on amd64 and arm64
# (docs/building.md, "arm64").
add_compile_options(-ffp-contract=off)

if(TCESTD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TCESTD_FUZZ)
  # Coverage for libFuzzer in every library; the fuzz targets add -fsanitize=fuzzer at link.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)

add_subdirectory(can)
add_subdirectory(estimators)
add_subdirectory(config)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(systemd)
add_subdirectory(man)
include(TcestdPackage)

if(TCESTD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TCESTD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TCESTD_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
