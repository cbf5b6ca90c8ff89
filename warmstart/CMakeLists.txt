# footfall_warmstart: the trajectory library and warm-start generator (59.8.2). Plain C++: no DDS.
find_package(nanoflann REQUIRED)
# SuiteSparse 5.12 (Debian) ships no CMake package: find CHOLMOD by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

add_library(footfall_warmstart
  src/features.cc
  src/trajectory_library.cc
  src/adaptation.cc
  src/warm_start_generator.cc
  src/problem_family.cc
)
target_include_directories(footfall_warmstart PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                               PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(footfall_warmstart PUBLIC footfall_cito
                      PRIVATE nanoflann::nanoflann nlohmann_json::nlohmann_json ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY} yaml-cpp)
add_subdirectory(service)   # footfall-warmstart

add_subdirectory(tool)
