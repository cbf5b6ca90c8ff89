# footfall-launch (docs/deployment.md): deployment files, process supervision. The library is also
# linked by its tests (tests/launch_test.cc).
add_library(footfall_launch STATIC src/deployment.cc src/supervisor.cc)
target_include_directories(footfall_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# footfall_services for its CPU lists (tuning.h); nothing of DDS runs in the launcher.
target_link_libraries(footfall_launch PUBLIC footfall_services yaml-cpp)

add_executable(footfall-launch main.cc)
target_link_libraries(footfall-launch PRIVATE footfall_launch CLI11::CLI11)

add_executable(footfall-discovery discovery_main.cc)
target_link_libraries(footfall-discovery PRIVATE footfall_services CLI11::CLI11)
