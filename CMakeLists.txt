cmake_minimum_required(VERSION 3.25)
project(agglofit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# Bitwise reproducibility across thread counts relies on a fixed summation order, not on the
# compiler: keep floating-point contraction off so every build sums and multiplies the same way.
# errno is never read: sqrt may be a single instruction.
add_compile_options(-Wall -Wextra -ffp-contract=off -fno-math-errno)
# For the machine it builds on by default: the contact kernels evaluate eight contacts at a time where
# the machine has AVX-512 (engine/lanes.h; README "Benchmark"). A binary for other machines needs
# -DAGGLOFIT_NATIVE=OFF (then one contact at a time, the same results bit for bit).
option(AGGLOFIT_NATIVE "Compile for the building machine's instruction set (-march=native)" ON)
if(AGGLOFIT_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native AGGLOFIT_HAS_MARCH_NATIVE)
  if(AGGLOFIT_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
    # GCC 12 flags its own _mm256_undefined_pd() as uninitialised wherever Eigen's AVX-512 reductions
    # inline it (a false positive in the compiler's headers, hundreds of times per build).
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      add_compile_options(-Wno-maybe-uninitialized)
    endif()
  endif()
endif()
# The contact kernels pass 8-double vectors between inline functions (engine/lanes.h); GCC notes that
# their ABI would differ with AVX-512, which matters only across separately compiled calls.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-psabi)
endif()
# Each target's sources compile in batches of 8 (unity build): the headers (Eigen, Ceres, nlohmann-json,
# GoogleTest) are parsed and their templates compiled once per batch, not once per file, and a clean
# build takes well under half the time (README "Tests"). A helper of one file's anonymous namespace
# must therefore not share its name with another file's of the same target; shared helpers of the
# tests live in tests/test_util.h. -DCMAKE_UNITY_BUILD=OFF compiles file by file.
set(CMAKE_UNITY_BUILD ON CACHE BOOL "Compile each target's sources in batches")
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8 CACHE STRING "Sources per unity batch")

# The instrumented tree (build-fuzz/, preset "sanitize" of CMakePresets.json): every library and test
# with ASan and UBSan (any UBSan finding aborts) at the build type's optimisation, and the libFuzzer
# targets of fuzz/ (scripts/fuzz.sh), which needs clang. Two lists keep it fast enough for the test
# suite (README "Sanitizers and fuzzing"): sanitizers/ubsan_ignorelist.txt takes UBSan's checks out of
# Eigen's headers (they kept Eigen's one-line functions from being inlined: a protocol run 6x slower
# than under ASan alone; our own code keeps every check), sanitizers/coverage_ignorelist.txt takes
# libFuzzer's coverage counters out of the DEM's step loop, which no fuzz target reaches.
option(AGGLOFIT_FUZZ "Instrument the tree with ASan and UBSan and build the libFuzzer targets of fuzz/ (clang only)" OFF)
if(AGGLOFIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AGGLOFIT_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/sanitizers/ubsan_ignorelist.txt
                      -fsanitize=fuzzer-no-link
                      -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/sanitizers/coverage_ignorelist.txt
                      -gline-tables-only -fno-omit-frame-pointer)
  # Neither make nor ccache reads the lists: their contents go into the command line, so that an
  # edit rebuilds.
  file(SHA1 ${PROJECT_SOURCE_DIR}/sanitizers/ubsan_ignorelist.txt ubsan_list)
  file(SHA1 ${PROJECT_SOURCE_DIR}/sanitizers/coverage_ignorelist.txt coverage_list)
  string(SHA1 lists "${ubsan_list}${coverage_list}")
  string(SUBSTRING "${lists}" 0 12 lists)
  add_compile_definitions(AGGLOFIT_SANITIZER_LISTS=${lists})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS sanitizers/ubsan_ignorelist.txt
                                                                 sanitizers/coverage_ignorelist.txt)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(CLI11 REQUIRED)
# The calibration layer (NLopt and Ceres fitters) builds on these; found here so a set-up problem
# shows at configure time.
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
# The evaluation farm (calibration/farm.h): on when an MPI is found; without it, one rank.
find_package(MPI COMPONENTS CXX QUIET)
option(AGGLOFIT_MPI "Spread independent runs over MPI ranks (mpirun -n K agglofit ...)" ${MPI_CXX_FOUND})
if(AGGLOFIT_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "AGGLOFIT_MPI is ON but no MPI was found (Debian: libopenmpi-dev openmpi-bin)")
endif()

add_subdirectory(engine)
add_subdirectory(protocol)
add_subdirectory(calibration)
add_subdirectory(app)
include(cmake/Install.cmake)
include(cmake/Python.cmake)
if(AGGLOFIT_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
