cmake_minimum_required(VERSION 3.16)
# C must be enabled as well as C++: Debian's PCL pulls in VTK, whose MPI target
# needs the C compiler at configure time.
project(semap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(SEMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEMAP_BUILD_BENCH "Build the benchmark programs" ON)
# Sanitizer build (scripts/test-sanitize.sh): -DSEMAP_SANITIZE=address,undefined
# instruments every target (library, apps, tests, benches) and makes every
# finding fatal, UBSan's included. Empty (the default): no change to the build.
set(SEMAP_SANITIZE "" CACHE STRING "-fsanitize= list for every target, e.g. address,undefined (empty: none)")
if(SEMAP_SANITIZE)
  set(SEMAP_SANITIZE_FLAGS -fsanitize=${SEMAP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${SEMAP_SANITIZE_FLAGS})
  add_link_options(${SEMAP_SANITIZE_FLAGS})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn features2d video)
# Ceres: the pose graph of loop closure (registration/pose_graph).
find_package(Ceres 2 REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree search octree registration features filters)
find_package(Boost 1.70 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
# Image files (io/image_file.hpp): PNG by libspng, JPEG by TurboJPEG.
find_package(PkgConfig REQUIRED)
pkg_check_modules(spng REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(turbojpeg REQUIRED IMPORTED_TARGET libturbojpeg)

# libFuzzer targets (scripts/fuzz.sh): -DSEMAP_FUZZ=ON with clang instruments
# the library and apps for coverage, ASan and UBSan (every finding fatal) and
# builds one fuzzer per input parser in tests/fuzz/. OFF: no change.
option(SEMAP_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(SEMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SEMAP_FUZZ needs clang: CC=clang CXX=clang++ cmake -DSEMAP_FUZZ=ON ...")
  endif()
  set(SEMAP_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(-fsanitize=fuzzer-no-link ${SEMAP_FUZZ_SANITIZERS})
  add_link_options(${SEMAP_FUZZ_SANITIZERS})
endif()

add_subdirectory(lib)
add_subdirectory(apps)

if(SEMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SEMAP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
