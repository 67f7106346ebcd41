# libFuzzer targets (RADFMM_FUZZ=ON, clang): the scene and mesh loaders,
# src/scene and what it needs of src/core, built with the fuzzer's coverage
# and ASan + UBSan (every report fatal). `make fuzz` builds and runs them;
# nothing else is built in this mode (no OpenMP, tests or benchmarks).

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "RADFMM_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(RADFMM_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all)
file(GLOB RADFMM_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/scene/*.cpp)
add_library(radfmm_fuzz_lib STATIC ${RADFMM_FUZZ_LIB_SOURCES}
  ${CMAKE_SOURCE_DIR}/src/core/atomic_file.cpp ${CMAKE_SOURCE_DIR}/fuzz/fuzz_inputs.cpp)
target_include_directories(radfmm_fuzz_lib PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/fuzz)
target_compile_options(radfmm_fuzz_lib PUBLIC ${RADFMM_FUZZ_SANITIZERS}
  -fsanitize=fuzzer-no-link -fno-omit-frame-pointer)
target_link_options(radfmm_fuzz_lib PUBLIC ${RADFMM_FUZZ_SANITIZERS})
target_link_libraries(radfmm_fuzz_lib PUBLIC Eigen3::Eigen OpenMeshCore fmt::fmt
  nlohmann_json::nlohmann_json)

foreach(target scene mesh)
  add_executable(fuzz_${target} ${CMAKE_SOURCE_DIR}/fuzz/fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE radfmm_fuzz_lib)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_scene PRIVATE
  RADFMM_FUZZ_MESH_DIR="${CMAKE_SOURCE_DIR}/fuzz/meshes")
