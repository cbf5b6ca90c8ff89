add_executable(footfall-verify main.cc)
target_link_libraries(footfall-verify PRIVATE footfall_referee CLI11::CLI11)
