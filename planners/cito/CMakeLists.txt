# footfall_cito: the CITO core. Plain C++ (Eigen, Ipopt, NLopt); no DDS.
add_library(footfall_cito
  src/problem.cc
  src/mpcc.cc
  src/complementarity.cc
  src/stationarity.cc
  src/ipopt_solver.cc
  src/ldl_kkt_solver.cc
  src/nlopt_solver.cc
  src/models/complementarity_exercise.cc
  src/models/bouncing_ball.cc
  src/models/planar_hopper.cc
  src/cito_problem.cc
  src/validation.cc
  src/plan.cc
  src/svg.cc
  src/problem_file.cc
  src/cito_solver.cc
)
# SuiteSparse 5.12 (Debian) ships no CMake package: AMD (the KKT solver's
# fill-reducing order) by hand.
find_path(SUITESPARSE_INCLUDE_DIR amd.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
target_include_directories(footfall_cito PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(footfall_cito PUBLIC Eigen3::Eigen PRIVATE PkgConfig::IPOPT NLopt::nlopt yaml-cpp nlohmann_json::nlohmann_json
                      simdjson::simdjson ${AMD_LIBRARY})
