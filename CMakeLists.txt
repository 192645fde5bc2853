cmake_minimum_required(VERSION 3.22)
project(agronav VERSION 0.1.0 LANGUAGES CXX)

# Agronav: crop-row navigation from one RGB camera (segmentation -> overlay ->
# semantic lines -> centerline -> steering). Every dependency is a Debian package.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AGRONAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AGRONAV_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(AGRONAV_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(AGRONAV_SANITIZE_THREADS "Build with ThreadSanitizer (scripts/setup.sh test-sanitize)" OFF)
option(AGRONAV_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only: scripts/fuzz.sh)" OFF)
# Shared libraries, always: a program that links agronav::core (or agronav,
# on the classical method) loads no libtorch, and agronav opens
# agronav_models only when a learned model is loaded (src/runtime/learned_models.hpp).
set(BUILD_SHARED_LIBS ON)
# The programs find the libraries beside them: build/lib from build/bin, and
# lib from bin once installed.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
include(GNUInstallDirs)  # before CMAKE_INSTALL_RPATH, which reads CMAKE_INSTALL_LIBDIR
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)
# oneDNN, the library libtorch runs its CPU convolutions on, called directly at
# inference (src/nn/inference_convolution.cpp); the same libdnnl libtorch
# loads. Found directly: Debian's CMake package for it also demands OpenCL (its
# GPU runtime), which the CPU API does not use.
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(AGRONAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # clang's vptr check needs the typeinfo of libtorch's classes, which it does not export.
    add_compile_options(-fno-sanitize=vptr)
  endif()
endif()
if(AGRONAV_SANITIZE_THREADS)
  if(AGRONAV_SANITIZE)
    message(FATAL_ERROR "AGRONAV_SANITIZE_THREADS and AGRONAV_SANITIZE exclude each other (one build each)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(AGRONAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AGRONAV_FUZZ needs clang (libFuzzer): CXX=clang++-14, as scripts/fuzz.sh sets it")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(src)
add_subdirectory(apps/agronav)
add_subdirectory(apps/agronav_ros)
include(cmake/install.cmake)
if(AGRONAV_FUZZ)
  add_subdirectory(fuzz)
endif()

if(AGRONAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(AGRONAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

message(STATUS "agronav ${PROJECT_VERSION}: build type ${CMAKE_BUILD_TYPE}, "
               "tests ${AGRONAV_BUILD_TESTS}, benchmarks ${AGRONAV_BUILD_BENCHMARKS}, "
               "sanitizers ${AGRONAV_SANITIZE}, thread sanitizer ${AGRONAV_SANITIZE_THREADS}, torch ${Torch_VERSION}, opencv ${OpenCV_VERSION}, "
               "ccache ${CCACHE_PROGRAM}")
