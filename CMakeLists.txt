cmake_minimum_required(VERSION 3.25)
project(mib VERSION 0.1.0 LANGUAGES C CXX)

# Layered targets, dependencies pointing one way:
#   mib_core     motion math (skeleton, poses, clips, kinematics, mirroring): Eigen only
#   mib_runtime  the embeddable in-betweening runtime (model file, network, controller, C API):
#                mib_core and Eigen only
#   mib_offline  file formats and profiles (BVH, GLB, assimp import, JSON profiles)
#   mib_eval     the evaluation harness; mib_train the LibTorch training layer
#   mib          the command-line tool, at the edge
option(MIB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MIB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MIB_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(MIB_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(MIB_NATIVE "Tune for the build machine (-march=native); off for portable builds" OFF)
option(MIB_BUILD_TRAINING "Build the LibTorch training layer (mib_train, mib train-phases)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

include(cmake/compiler_settings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(assimp REQUIRED)
if(MIB_BUILD_TRAINING)
  # LibTorch (Debian's libtorch-dev). Without it everything else still builds; only the training
  # layer and its commands are left out.
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    message(STATUS "LibTorch not found (install libtorch-dev): the training layer is skipped")
    set(MIB_BUILD_TRAINING OFF)
  endif()
endif()

add_subdirectory(src)
add_subdirectory(tools)
add_subdirectory(examples/c_api)

if(MIB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MIB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(MIB_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
