add_executable(footfall_solve_bench solve_bench.cc)
target_link_libraries(footfall_solve_bench PRIVATE footfall_cito benchmark::benchmark)
target_compile_definitions(footfall_solve_bench PRIVATE FOOTFALL_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
