# footfall-planner: the planner worker process (DDS) around JobRunner (no DDS).
add_library(footfall_job_runner job_runner.cc)
target_include_directories(footfall_job_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(footfall_job_runner PUBLIC footfall_cito)

add_executable(footfall-planner main.cc)
target_link_libraries(footfall-planner PRIVATE footfall_job_runner footfall_services)
