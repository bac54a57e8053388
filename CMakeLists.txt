cmake_minimum_required(VERSION 3.20)
project(silodem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SILODEM_ENABLE_TESTS "Build the GoogleTest suite" ON)
option(SILODEM_ENABLE_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(SILODEM_ENABLE_SANITIZERS "Build with address and undefined-behaviour sanitizers" OFF)
# The force kernels are written for the compiler to vectorise; -march=native gives AVX2 /
# AVX-512 on the machines this runs on. Bits are reproducible for one binary (the contract).
set(SILODEM_ARCH "native" CACHE STRING "Value for -march (empty: compiler default)")
# g++ 12 has no model of Zen 5 and tunes -march=native there as znver3, whose 8-lane gathers in
# the auto-vectorised force law are slower on this machine than the vectors that generic
# tuning builds from scalar loads: the step is 5 to 8 % faster (bench/RESULTS.md). Tuning
# changes no result: same bits.
set(SILODEM_TUNE "generic" CACHE STRING "Value for -mtune (empty: the compiler's choice)")

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)

# Reproducible floating point: no contraction into FMA, no fast-math (value-changing); errno
# and FP-exception flags are not used, so sqrt and selects compile to plain instructions.
set(SILODEM_FP_FLAGS -ffp-contract=off -fno-fast-math -fno-math-errno -fno-trapping-math)
add_compile_options(-Wall -Wextra -Wpedantic ${SILODEM_FP_FLAGS})
if(SILODEM_ARCH)
  add_compile_options(-march=${SILODEM_ARCH})
endif()
if(SILODEM_TUNE)
  add_compile_options(-mtune=${SILODEM_TUNE})
endif()
# Instruction scheduling before register allocation, aware of register pressure: the SIMD
# force kernels keep more values live than there are registers; 2 to 3 % faster, same bits.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fschedule-insns -fsched-pressure)
endif()
if(SILODEM_ENABLE_SANITIZERS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

file(GLOB SILODEM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM SILODEM_CORE_SOURCES ${CMAKE_SOURCE_DIR}/src/main.cpp)
add_library(silodem_core STATIC ${SILODEM_CORE_SOURCES})
target_include_directories(silodem_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR}
                                                ${XXHASH_INCLUDE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(silodem_core PUBLIC OpenMP::OpenMP_CXX fmt::fmt toml11::toml11 CLI11::CLI11
                                          nlohmann_json::nlohmann_json
                                          Eigen3::Eigen ${HDF5_C_LIBRARIES} ${XXHASH_LIBRARY})
target_compile_definitions(silodem_core PUBLIC SILODEM_VERSION="${PROJECT_VERSION}")

add_executable(silodem src/main.cpp)
target_link_libraries(silodem PRIVATE silodem_core)

if(SILODEM_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SILODEM_ENABLE_BENCHMARKS)
  add_subdirectory(bench)
endif()
