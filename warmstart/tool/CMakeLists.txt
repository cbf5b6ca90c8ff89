# footfall-library: build a trajectory library from a problem family, inspect it, query it.
add_executable(footfall-library main.cc build.cc stats.cc query.cc)
target_link_libraries(footfall-library PRIVATE footfall_warmstart footfall_cito CLI11::CLI11)
