# footfall_referee: replays plans in MuJoCo (an independent physics engine) and judges them.
# Plain C++ over footfall_cito and MuJoCo; no DDS. docs/referee.md.
find_package(mujoco REQUIRED)
# Debian's libmujoco-dev 2.2.2 lists /usr/include/libqhull_r/ (from libqhull-dev, which it does
# not depend on) among its target's include directories; MuJoCo's headers never include qhull,
# so keep only the directories that exist instead of installing a package nobody uses.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing)
foreach(_dir IN LISTS _mujoco_includes)
  if(EXISTS "${_dir}")
    list(APPEND _mujoco_existing "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
add_library(footfall_referee
  src/mjcf.cc
  src/referee.cc
  src/quadruped_referee.cc
)
target_include_directories(footfall_referee PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(footfall_referee PUBLIC footfall_cito mujoco::mujoco PRIVATE nlohmann_json::nlohmann_json)
