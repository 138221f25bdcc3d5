cmake_minimum_required(VERSION 3.20)
project(BallastDEM VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are refused: use cmake -S . -B build")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BDEM_WERROR "Treat compiler warnings as errors" OFF)
option(BDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BDEM_BUILD_TESTS "Build the test suite" ON)
option(BDEM_BUILD_BENCH "Build the benchmarks" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(BdemWarnings)
include(BdemSanitizers)
include(BdemPrecompiled)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# optional: with it the tools also run on several processes (mpirun -np N <tool> -parallel)
find_package(MPI COMPONENTS CXX)

add_subdirectory(libs)
add_subdirectory(applications)

if(BDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(BDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
