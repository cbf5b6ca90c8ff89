add_executable(footfall-solve main.cc)
target_link_libraries(footfall-solve PRIVATE footfall_cito footfall_referee CLI11::CLI11)
