# footfall-library: build a trajectory library from a problem family, inspect it, query it.
add_executable(footfall-library main.cc build.cc stats.cc query.cc)
# footfall_referee: a plan enters the library only if MuJoCo executes it (--requires-referee).
target_link_libraries(footfall-library PRIVATE footfall_warmstart footfall_cito footfall_referee CLI11::CLI11)
