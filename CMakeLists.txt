cmake_minimum_required(VERSION 3.25)
project(footfall VERSION 0.1.0 LANGUAGES CXX)

# Footfall: contact-implicit trajectory optimization (CITO) as a pipeline of processes.
# The CITO core (planners/cito) is a plain C++ library without DDS.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FOOTFALL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FOOTFALL_BUILD_BENCH "Build the benchmarks in bench/" ON)

option(FOOTFALL_FUZZ "Also build the libFuzzer harnesses of tests/fuzz (clang; everything with AddressSanitizer)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(FOOTFALL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FOOTFALL_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++): libFuzzer is clang's")
  endif()
  # Coverage for the fuzzer and ASan in every library the harnesses reach, not only in the harnesses.
  add_compile_options(-fsanitize=address,fuzzer-no-link -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt 2.7 REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(simdjson REQUIRED)

add_subdirectory(idl)
add_subdirectory(services)
add_subdirectory(planners)
add_subdirectory(warmstart)
add_subdirectory(gateway)
add_subdirectory(logs)
add_subdirectory(launch)

if(FOOTFALL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(FOOTFALL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Install layout, systemd units and the Debian package (docs/deployment.md); after every program.
add_subdirectory(deploy)
