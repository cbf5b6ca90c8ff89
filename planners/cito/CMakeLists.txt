# footfall_cito: the CITO core. Plain C++ (Eigen, Ipopt, NLopt); no DDS.
# One folder per concern: nlp (variable/constraint/cost sets, autodiff, backends), mpcc
# (complementarity strategies, stationarity), models, terrain, transcription (the CITO NLP,
# problem files), plan (plans, validation), pictures (SVG).
add_library(footfall_cito
  src/nlp/ipopt_solver.cc
  src/nlp/ldl_kkt_solver.cc
  src/nlp/nlopt_solver.cc
  src/nlp/problem.cc
  src/mpcc/complementarity.cc
  src/mpcc/mpcc.cc
  src/mpcc/stationarity.cc
  src/models/bouncing_ball.cc
  src/models/complementarity_exercise.cc
  src/models/planar_biped.cc
  src/models/planar_hopper.cc
  src/transcription/cito_problem.cc
  src/transcription/cito_solver.cc
  src/transcription/problem_file.cc
  src/transcription/quadruped_problem.cc
  src/transcription/quadruped_problem_file.cc
  src/plan/plan.cc
  src/plan/validation.cc
  src/plan/quadruped_validation.cc
  src/plan/quadruped_plan.cc
  src/pictures/svg.cc
  src/pictures/quadruped_svg.cc
)
include(GNUInstallDirs)
# SuiteSparse 5.12 (Debian) ships no CMake package: AMD (the KKT solver's
# fill-reducing order) by hand.
find_path(SUITESPARSE_INCLUDE_DIR amd.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
target_include_directories(footfall_cito PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(footfall_cito PUBLIC Eigen3::Eigen PRIVATE PkgConfig::IPOPT NLopt::nlopt yaml-cpp nlohmann_json::nlohmann_json
                      simdjson::simdjson ${AMD_LIBRARY})

# Installed as the package `footfall` (find_package(footfall), target footfall::cito;
# docs/mpcc.md, examples/mpcc).
add_library(footfall::cito ALIAS footfall_cito)
set_target_properties(footfall_cito PROPERTIES EXPORT_NAME cito)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS footfall_cito EXPORT footfallTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT footfallTargets NAMESPACE footfall:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/footfall)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/footfallConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/footfallConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/footfall)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/footfallConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/footfallConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/footfallConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/footfall)
