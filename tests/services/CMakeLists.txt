# Tests of idl/ and services/ over real Fast DDS. Added from the top level inside the
# FOOTFALL_BUILD_TESTS block (GTest found, enable_testing() done):  add_subdirectory(tests/services)
#
# Every DDS test uses its own domain id (40 + index, see dds_test_util.h) and a partition unique to
# the run, so `ctest -j` and concurrent runs by other people on the same host do not interfere.
include(GoogleTest)

add_library(footfall_dds_test_util STATIC dds_test_util.cc)
target_include_directories(footfall_dds_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(footfall_dds_test_util PUBLIC footfall_services)

# The peer process of the cross-process tests.
add_executable(footfall_dds_echo dds_echo.cc)
target_link_libraries(footfall_dds_echo PRIVATE footfall_dds_test_util)

# Target services_<file>: e.g. services_topics_test from topics_test.cc.
function(footfall_services_test name)
  set(target services_${name})
  add_executable(${target} ${name}.cc)
  target_link_libraries(${target} PRIVATE footfall_dds_test_util GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE FOOTFALL_DDS_ECHO="$<TARGET_FILE:footfall_dds_echo>")
  add_dependencies(${target} footfall_dds_echo)
  # Each test case runs as its own process (own participants, own signal state).
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 30 LABELS dds
                       FIXTURES_REQUIRED footfall_shm)
endfunction()

footfall_services_test(topics_test)
footfall_services_test(large_sample_test)
footfall_services_test(durability_test)
footfall_services_test(liveliness_test)
footfall_services_test(participant_test)
footfall_services_test(process_services_test)
footfall_services_test(tuning_test)
footfall_services_test(profiles_test)
