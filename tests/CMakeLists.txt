include(GoogleTest)

# footfall_test(name [libraries...] [ALONE gtest_filter]): the tests matching ALONE run with
# no other test at the same time (RUN_SERIAL).
function(footfall_test name)
  cmake_parse_arguments(ARG "" "ALONE" "" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE footfall_cito GTest::gtest_main ${ARG_UNPARSED_ARGUMENTS})
  # test_files.h: the shipped examples and the test fixtures.
  target_compile_definitions(${name} PRIVATE FOOTFALL_EXAMPLES="${PROJECT_SOURCE_DIR}/examples"
    FOOTFALL_FIXTURES="${PROJECT_SOURCE_DIR}/tests/fixtures")
  if(ARG_ALONE)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_ALONE}"
      PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED footfall_shm)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_ALONE}"
      PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED footfall_shm RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED footfall_shm)
  endif()
endfunction()

# Processes killed by the tests leave Fast DDS shared-memory files. Each test removes its own
# domain's ports (shm_cleanup.h); `fastdds shm clean` (fastdds-tools) runs once, after every test,
# since during the run it could free ports another test still needs kept (docs/topics.md).
find_program(FASTDDS_TOOL fastdds REQUIRED)
add_test(NAME footfall_shm_clean COMMAND ${FASTDDS_TOOL} shm clean)
set_tests_properties(footfall_shm_clean PROPERTIES FIXTURES_CLEANUP footfall_shm)

footfall_test(mpcc_test)
# A user's program (examples/mpcc) builds against the installed package.
add_test(NAME install_package_builds_user_program
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_package_test.cmake)
set_tests_properties(install_package_builds_user_program PROPERTIES TIMEOUT 600 RESOURCE_LOCK footfall_install)
# The MPCC collection (tests/mpcc_collection): also built into bench/mpcc_collection_bench.
footfall_test(mpcc_collection_test)
target_sources(mpcc_collection_test PRIVATE mpcc_collection/mpcc_collection.cc)
target_include_directories(mpcc_collection_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
footfall_test(nlopt_solver_test PkgConfig::IPOPT)
footfall_test(planar_rigid_body_test)
footfall_test(plan_test)
footfall_test(svg_test)

footfall_test(footfall_solve_cli_test)
target_compile_definitions(footfall_solve_cli_test PRIVATE FOOTFALL_SOLVE="$<TARGET_FILE:footfall-solve>")
add_dependencies(footfall_solve_cli_test footfall-solve)

footfall_test(problem_file_test)
footfall_test(task_check_test)
footfall_test(cito_test)
footfall_test(gateway_core_test footfall_gateway_core)
add_subdirectory(services)

# Real processes over real Fast DDS.
# The deadline test races a wall-clock deadline against two solves, so it runs alone: with six
# tests at once on the 2 cores, relax took 4.5 times longer than alone and missed it (3 of 4
# `ctest -j6` runs).
footfall_test(pipeline_test footfall_services nlohmann_json::nlohmann_json ALONE "Pipeline.Deadline*")
target_compile_definitions(pipeline_test PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>" FOOTFALL_FOLLOW="$<TARGET_FILE:footfall-follow>"
  FOOTFALL_SOLVE="$<TARGET_FILE:footfall-solve>" FOOTFALL_VERIFY="$<TARGET_FILE:footfall-verify>")
add_dependencies(pipeline_test footfall-gateway footfall-planner footfall footfall-follow footfall-solve footfall-verify)
# Restarts (kill -9 at each stage of a request) and a hot-standby gateway (issue 13 items 5, 6).
footfall_test(failover_test footfall_services)
target_compile_definitions(failover_test PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>")
add_dependencies(failover_test footfall-gateway footfall-planner footfall)
footfall_test(hessian_blocks_test)
footfall_test(ldl_kkt_solver_test)
footfall_test(warmstart_test footfall_warmstart)
footfall_test(warmstart_pipeline_test footfall_warmstart footfall_services)
target_compile_definitions(warmstart_pipeline_test PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>" FOOTFALL_WARMSTART="$<TARGET_FILE:footfall-warmstart>")
add_dependencies(warmstart_pipeline_test footfall-gateway footfall-planner footfall footfall-warmstart)

# Problem families and the footfall-library tool (issue 4).
footfall_test(warmstart_family_test footfall_warmstart)
footfall_test(footfall_library_cli_test footfall_warmstart nlohmann_json::nlohmann_json)
target_include_directories(footfall_library_cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(footfall_library_cli_test PRIVATE FOOTFALL_LIBRARY="$<TARGET_FILE:footfall-library>"
  FOOTFALL_SOLVE="$<TARGET_FILE:footfall-solve>")
add_dependencies(footfall_library_cli_test footfall-library footfall-solve)
footfall_test(terrain_test)

# The MuJoCo referee (docs/referee.md): its twin, its judgements and footfall-verify.
footfall_test(referee_test footfall_referee)
target_compile_definitions(referee_test PRIVATE FOOTFALL_VERIFY="$<TARGET_FILE:footfall-verify>"
  FOOTFALL_SOLVE="$<TARGET_FILE:footfall-solve>")
add_dependencies(referee_test footfall-verify footfall-solve)
footfall_test(variational_test footfall_referee)
# The five-link biped (issue 14): its model, and one step solved and executed in MuJoCo.
footfall_test(planar_biped_test footfall_referee)
footfall_test(contact_conditions_test)

# A hostile peer against the real pipeline (issue 13): over-long ids, poison problems, forged results
# and answers, a request that kills planners.
footfall_test(hostile_test footfall_services)
target_compile_definitions(hostile_test PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>" FOOTFALL_WARMSTART="$<TARGET_FILE:footfall-warmstart>"
  FOOTFALL_SOLVE="$<TARGET_FILE:footfall-solve>")
add_dependencies(hostile_test footfall-gateway footfall-planner footfall footfall-warmstart footfall-solve)

# The DDS Security profile (issue 13 item 2): a test PKI made at test time, the pipeline with
# --security, and participants without credentials or with another role's.
footfall_test(security_test footfall_services)
target_compile_definitions(security_test PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>" FOOTFALL_WARMSTART="$<TARGET_FILE:footfall-warmstart>"
  FOOTFALL_MAKE_TEST_PKI="${PROJECT_SOURCE_DIR}/deploy/security/make_test_pki.sh")
add_dependencies(security_test footfall-gateway footfall-planner footfall footfall-warmstart)

# Another client or vendor (issue 13 item 10): cancel, late-joining error readers, and a Cyclone DDS
# program (tests/cyclone) when Cyclone DDS is installed.
footfall_test(interop_test footfall_services)
target_compile_definitions(interop_test PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>")
add_dependencies(interop_test footfall-gateway footfall-planner footfall)
find_package(CycloneDDS QUIET)
find_program(CYCLONEDDS_IDLC idlc)  # cyclonedds-tools; the -dev package alone has no compiler
if(CycloneDDS_FOUND AND CYCLONEDDS_IDLC)
  enable_language(C)
  # Cyclone's own C types from the same IDL, final (its default may become appendable).
  idlc_generate(TARGET footfall_cyclone_types FILES ${PROJECT_SOURCE_DIR}/idl/footfall.idl DEFAULT_EXTENSIBILITY final)
  add_executable(footfall-cyclone-client cyclone/footfall_cyclone_client.c)
  target_link_libraries(footfall-cyclone-client PRIVATE footfall_cyclone_types CycloneDDS::ddsc)
  target_compile_definitions(interop_test PRIVATE FOOTFALL_CYCLONE_CLIENT="$<TARGET_FILE:footfall-cyclone-client>")
  add_dependencies(interop_test footfall-cyclone-client)
else()
  message(STATUS "Cyclone DDS (library and idlc) not found: interop_test skips its Cyclone test "
                 "(deploy/bootstrap.sh installs it)")
endif()

add_subdirectory(fuzz)
add_subdirectory(logs)

# footfall-launch and the deployment files (issue 16): tests/launch_test.cc.
footfall_test(launch_test footfall_launch)
target_compile_definitions(launch_test PRIVATE FOOTFALL_LAUNCH="$<TARGET_FILE:footfall-launch>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>"
  FOOTFALL_LOCAL_DEPLOYMENT="${PROJECT_SOURCE_DIR}/deploy/local.yaml")
add_dependencies(launch_test footfall-launch footfall-gateway footfall-planner footfall footfall-warmstart)
# Several hosts as network namespaces (root; skipped elsewhere): tests/netns_test.cc.
footfall_test(netns_test footfall_services)
target_compile_definitions(netns_test PRIVATE FOOTFALL_LAUNCH="$<TARGET_FILE:footfall-launch>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>"
  FOOTFALL_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
add_dependencies(netns_test footfall-launch footfall-gateway footfall-planner footfall footfall-warmstart)
# The Debian package (issue 16 item 3): tests/package_test.cmake.
add_test(NAME package_deb_installs_and_runs
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/package_test.cmake)
# One install of the build tree at a time (this one's cpack and the test above's cmake --install).
set_tests_properties(package_deb_installs_and_runs PROPERTIES TIMEOUT 600 RESOURCE_LOCK footfall_install)
# The single-rigid-body quadruped (issue 14 item 2): SO(3), 3-D terrain, contact-implicit solves.
footfall_test(quadruped_test footfall_referee)
# The quadruped in the pipeline's formats (issue 14): problem file, plan.json, task check, warm start.
footfall_test(quadruped_problem_test)
# The quadruped's picture (issue 14 item 6): side and top views, contact timeline, forces.
footfall_test(quadruped_svg_test)
