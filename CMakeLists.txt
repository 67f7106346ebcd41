cmake_minimum_required(VERSION 3.22)
project(radfmm VERSION 0.1.0 LANGUAGES CXX)

# radfmm: radiosity accelerated by the kernel-independent FMM.
# Dependencies are Debian packages found with find_package (`make deps`).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RADFMM_PORTABLE "Build without -march=native (portable binaries)" OFF)
option(RADFMM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(RADFMM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RADFMM_BUILD_BENCH "Build the Google Benchmark binary" ON)
option(RADFMM_FUZZ "Build only the libFuzzer targets of fuzz/ (clang; make fuzz)" OFF)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(NOT RADFMM_PORTABLE)
  # The pair loops vectorise with AVX-512 here; 512- and 256-bit vectors
  # measured the same (AMD Zen splits 512-bit operations), so GCC's default
  # preferred width is kept.
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12's own avx512fintrin.h trips -Wmaybe-uninitialized when Eigen's
  # AVX-512 packets inline it (GCC bug 105593, fixed in GCC 13).
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(RADFMM_SANITIZE)
  # ASan and UBSan; every UBSan report is fatal (-fno-sanitize-recover), so a
  # test that triggers one fails instead of printing and passing. GCC leaves
  # float-to-integer overflow out of "undefined"; it is asked for by name.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow
                      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
  # Bounds checks of std containers (no ABI change, unlike _GLIBCXX_DEBUG)
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(RADFMM_FUZZ)
  include(fuzz/fuzz.cmake)
  return()
endif()
find_package(OpenMP REQUIRED)
# Sweeps sharded over ranks and direct split over ranks (libopenmpi-dev);
# MPI_Init only under a launcher (parallel/mpi_session.hpp)
# The C API from C++, without the deprecated C++ bindings
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
# Rendering: Embree 3 for rays (libembree-dev), stb_image_write for PNG
# (libstb-dev, header only: render/png_file.cpp holds its implementation).
find_package(embree 3 REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)

# Provenance baked into the binary: compiler and flags at configure time, the
# git commit and dirty flag re-read at every build (git_info.cmake rewrites
# the generated file only when they change), so provenance never goes stale.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
get_directory_property(_opts COMPILE_OPTIONS)
string(REPLACE ";" " " _opts "${_opts}")
set(RADFMM_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} ${_opts}")
string(STRIP "${RADFMM_CXX_FLAGS}" RADFMM_CXX_FLAGS)
configure_file(src/core/build_info.cpp.in ${CMAKE_BINARY_DIR}/generated/build_info.cpp @ONLY)
add_custom_target(radfmm_git_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/git_info.cpp
          -P ${CMAKE_SOURCE_DIR}/src/core/git_info.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_info.cpp
  COMMENT "Reading git commit")

file(GLOB_RECURSE RADFMM_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER RADFMM_LIB_SOURCES EXCLUDE REGEX ".*/src/cli/.*")
list(FILTER RADFMM_LIB_SOURCES EXCLUDE REGEX ".*/src/parallel/.*")
# MPI in a library of its own: only its sources include mpi.h and see MPI's
# flags (its headers do not), everything links it
file(GLOB RADFMM_MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/parallel/*.cpp)
add_library(radfmm_mpi STATIC ${RADFMM_MPI_SOURCES})
target_include_directories(radfmm_mpi PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(radfmm_mpi PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE MPI::MPI_CXX)
add_library(radfmm_lib STATIC ${RADFMM_LIB_SOURCES}
  ${CMAKE_BINARY_DIR}/generated/build_info.cpp
  ${CMAKE_BINARY_DIR}/generated/git_info.cpp)
add_dependencies(radfmm_lib radfmm_git_info)
# The mixed pairs' screen takes a square root in its vectorised loop: a libm
# call that may set errno keeps GCC from vectorising it (methods/mixed_pairs.cpp)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/methods/mixed_pairs.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_include_directories(radfmm_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_include_directories(radfmm_lib PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(radfmm_lib PUBLIC Eigen3::Eigen OpenMeshCore fmt::fmt
  nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX embree radfmm_mpi)

file(GLOB RADFMM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(radfmm ${RADFMM_CLI_SOURCES})
target_link_libraries(radfmm PRIVATE radfmm_lib CLI11::CLI11)

if(RADFMM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB RADFMM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  # fuzz_inputs.cpp: what the fuzz targets run on one input, replayed on the
  # committed corpus by test_fuzz_corpus.cpp
  add_executable(radfmm_tests ${RADFMM_TEST_SOURCES} ${CMAKE_SOURCE_DIR}/fuzz/fuzz_inputs.cpp)
  target_include_directories(radfmm_tests PRIVATE ${CMAKE_SOURCE_DIR}/fuzz)
  target_link_libraries(radfmm_tests PRIVATE radfmm_lib GTest::gtest_main)
  target_compile_definitions(radfmm_tests PRIVATE
    RADFMM_BINARY="$<TARGET_FILE:radfmm>"
    RADFMM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(radfmm_tests radfmm)
  include(GoogleTest)
  # Passive OpenMP waiting: with the default spinning, a test's threads stall
  # for whole time slices when the machine is shared (measured on 2 cores at
  # load 6: 6.9 s active against 0.84 s passive for the same test).
  gtest_discover_tests(radfmm_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")
  # radfmm under mpirun (issue 13): 2-rank direct equals one process, a sweep
  # over 2 ranks runs each configuration once
  add_test(NAME mpi_ranks
    COMMAND sh ${CMAKE_SOURCE_DIR}/tests/mpi/mpi_test.sh $<TARGET_FILE:radfmm> ${CMAKE_SOURCE_DIR})
  set_tests_properties(mpi_ranks PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()

if(RADFMM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB RADFMM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  add_executable(radfmm_bench ${RADFMM_BENCH_SOURCES})
  target_link_libraries(radfmm_bench PRIVATE radfmm_lib benchmark::benchmark)
  target_compile_definitions(radfmm_bench PRIVATE RADFMM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# The pass/fail gate of `make bench-compare` over compare.py's report; not
# part of radfmm_bench (bench/*.cpp are globbed into it). Its self-check runs
# it on the hand-written reports in tools/fixtures/.
add_executable(radfmm_bench_gate tools/bench_gate.cpp)
target_link_libraries(radfmm_bench_gate PRIVATE nlohmann_json::nlohmann_json fmt::fmt
  CLI11::CLI11)
if(RADFMM_BUILD_TESTS)
  add_test(NAME bench_gate_selfcheck
    COMMAND sh ${CMAKE_SOURCE_DIR}/tools/bench_gate_selfcheck.sh
            $<TARGET_FILE:radfmm_bench_gate> ${CMAKE_SOURCE_DIR}/tools/fixtures)
endif()
