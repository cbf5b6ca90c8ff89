# Topic logs (issue 15, docs/logs.md): the MCAP library, the re-solve, and the tools as processes over
# real Fast DDS (domains 170-199), checked by an independent reader (node/: @mcap/core and Foxglove's
# OMG IDL parser and CDR deserializer, pinned in node/package-lock.json).
include(GoogleTest)

add_executable(logs_mcap_test mcap_test.cc)
target_link_libraries(logs_mcap_test PRIVATE footfall_logs GTest::gtest_main PkgConfig::ZSTD)
target_compile_definitions(logs_mcap_test PRIVATE FOOTFALL_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
gtest_discover_tests(logs_mcap_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The node check runs from a copy in the build tree, installed with `npm ci` from the lockfile (no
# node_modules in the source tree). Without node or npm the install test is skipped (code 77) and the
# process test skips its node part, saying so.
find_program(FOOTFALL_NODE_EXECUTABLE node)
set(FOOTFALL_MCAP_NODE_DIR ${CMAKE_CURRENT_BINARY_DIR}/node)
add_test(NAME logs_node_install
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/node_install.sh ${CMAKE_CURRENT_SOURCE_DIR}/node ${FOOTFALL_MCAP_NODE_DIR})
set_tests_properties(logs_node_install PROPERTIES FIXTURES_SETUP logs_node SKIP_RETURN_CODE 77 TIMEOUT 300)

add_executable(logs_record_replay_test record_replay_test.cc)
target_include_directories(logs_record_replay_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(logs_record_replay_test PRIVATE footfall_logs GTest::gtest_main)
if(NOT FOOTFALL_NODE_EXECUTABLE)
  set(FOOTFALL_NODE_EXECUTABLE node)
endif()
target_compile_definitions(logs_record_replay_test PRIVATE
  FOOTFALL_RECORD="$<TARGET_FILE:footfall-record>" FOOTFALL_REPLAY="$<TARGET_FILE:footfall-replay>"
  FOOTFALL_LOG="$<TARGET_FILE:footfall-log>" FOOTFALL_GATEWAY="$<TARGET_FILE:footfall-gateway>"
  FOOTFALL_PLANNER="$<TARGET_FILE:footfall-planner>" FOOTFALL_CLIENT="$<TARGET_FILE:footfall>"
  FOOTFALL_NODE="${FOOTFALL_NODE_EXECUTABLE}" FOOTFALL_MCAP_NODE_DIR="${FOOTFALL_MCAP_NODE_DIR}"
  FOOTFALL_EXAMPLES="${PROJECT_SOURCE_DIR}/examples" FOOTFALL_IDL_FILE="${PROJECT_SOURCE_DIR}/idl/footfall.idl")
add_dependencies(logs_record_replay_test footfall-record footfall-replay footfall-log footfall-gateway footfall-planner footfall)
# One ctest each (not gtest_discover_tests: its PROPERTIES cannot carry the two fixtures' list).
foreach(name RecordedPipelineRunReadsReplaysAndResolves KilledRecorderLeavesAReadableFile
             ReplayedTransientLocalTopicsServeLateJoiners ReplayWindowRateAndLoop SplitFilesEachReadOnTheirOwn
             ReadsALogTheMcapProjectsWriterWrote ToolsNameTheFileAndTheOffsetOfBadInput)
  add_test(NAME Logs.${name} COMMAND logs_record_replay_test --gtest_filter=Logs.${name})
  set_tests_properties(Logs.${name} PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED "footfall_shm;logs_node")
endforeach()
