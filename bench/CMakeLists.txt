add_executable(footfall_solve_bench solve_bench.cc)
target_link_libraries(footfall_solve_bench PRIVATE footfall_cito benchmark::benchmark)
target_compile_definitions(footfall_solve_bench PRIVATE FOOTFALL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(footfall_pipeline_bench pipeline_bench.cc)
target_include_directories(footfall_pipeline_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(footfall_pipeline_bench PRIVATE footfall_cito footfall_services)
target_compile_definitions(footfall_pipeline_bench PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(footfall_pipeline_bench footfall-gateway footfall-planner)
if(TARGET footfall_dds_echo)  # with the tests: the bare DDS hop, measured in the same run
  target_link_libraries(footfall_pipeline_bench PRIVATE footfall_dds_test_util)
  target_compile_definitions(footfall_pipeline_bench PRIVATE FOOTFALL_DDS_ECHO="$<TARGET_FILE:footfall_dds_echo>")
  add_dependencies(footfall_pipeline_bench footfall_dds_echo)
endif()

# One gateway fed by fake workers that answer at once (issue 16 item 6; BENCHMARKS.md, "Deployment").
add_executable(footfall_gateway_capacity_bench gateway_capacity_bench.cc)
target_include_directories(footfall_gateway_capacity_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(footfall_gateway_capacity_bench PRIVATE footfall_cito footfall_services CLI11::CLI11)
target_compile_definitions(footfall_gateway_capacity_bench PRIVATE
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(footfall_gateway_capacity_bench footfall-gateway)

# Jacobian and Hessian cost of the hopper's blocks (fast jet paths vs dense Eigen AD).
add_executable(footfall_hessian_bench hessian_blocks.cc)
target_link_libraries(footfall_hessian_bench PRIVATE footfall_cito benchmark::benchmark)

# Warm vs cold starts on a held-apart problem family (issue 4; results in BENCHMARKS.md).
add_executable(footfall_warmstart_bench warmstart_bench.cc)
target_link_libraries(footfall_warmstart_bench PRIVATE footfall_warmstart footfall_cito CLI11::CLI11
                      nlohmann_json::nlohmann_json)

# The KKT solvers (LDL^T, MUMPS) over multistart seeds: failures and iterations (docs/linear_solver.md).
add_executable(footfall_multistart_bench multistart_bench.cc)
target_link_libraries(footfall_multistart_bench PRIVATE footfall_cito)
target_compile_definitions(footfall_multistart_bench PRIVATE FOOTFALL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The MPCC collection (tests/mpcc_collection): optimal / local / wrong / failed per strategy x backend.
add_executable(footfall_mpcc_collection_bench mpcc_collection_bench.cc ${PROJECT_SOURCE_DIR}/tests/mpcc_collection/mpcc_collection.cc)
target_include_directories(footfall_mpcc_collection_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(footfall_mpcc_collection_bench PRIVATE footfall_cito)

# Topic logs (issue 15): recorder throughput and size, replay timing, a recorder alongside the pipeline.
add_executable(footfall_logs_bench logs_bench.cc)
target_include_directories(footfall_logs_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(footfall_logs_bench PRIVATE footfall_logs)
target_compile_definitions(footfall_logs_bench PRIVATE
  FOOTFALL_RECORD="$<TARGET_FILE:footfall-record>" FOOTFALL_REPLAY="$<TARGET_FILE:footfall-replay>"
  FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>" FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>"
  FOOTFALL_CLIENT="$<TARGET_FILE:footfall>" FOOTFALL_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(footfall_logs_bench footfall-record footfall-replay footfall-gateway footfall-planner footfall)

# The single-rigid-body quadruped on TOWR's flat task and random variations (issue 14; BENCHMARKS.md, "Quadruped").
add_executable(footfall_quadruped_bench quadruped_bench.cc)
target_link_libraries(footfall_quadruped_bench PRIVATE footfall_referee footfall_cito CLI11::CLI11)
