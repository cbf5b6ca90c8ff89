# A user's program against an installed Footfall:
#   cmake --install <footfall build dir> --prefix <prefix>
#   cmake -S examples/mpcc -B build-mpcc -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-mpcc
cmake_minimum_required(VERSION 3.25)
project(footfall_mpcc_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(footfall REQUIRED)
add_executable(mpcc_example main.cc)
target_link_libraries(mpcc_example PRIVATE footfall::cito)
