# ctest: `cmake --install` into a prefix inside the build tree, then configure, build and run
# examples/mpcc against it with find_package(footfall) (docs/mpcc.md). Arguments:
# -DBUILD_DIR=<footfall build tree> -DSOURCE_DIR=<footfall source tree>.
set(prefix "${BUILD_DIR}/install-test/prefix")
set(user_build "${BUILD_DIR}/install-test/user-build")
file(REMOVE_RECURSE "${BUILD_DIR}/install-test")
include(${CMAKE_CURRENT_LIST_DIR}/script_run.cmake)
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/mpcc" -B "${user_build}" "-DCMAKE_PREFIX_PATH=${prefix}")
run(${CMAKE_COMMAND} --build "${user_build}")
run("${user_build}/mpcc_example")
message(STATUS "${last_output}")
if(NOT last_output MATCHES "status solved")
  message(FATAL_ERROR "the installed example did not solve:\n${last_output}")
endif()
