# libFuzzer harnesses (issue 13 item 11): the problem parser, the plan reader, the warm-start
# library reader and the gateway's request handling; seeds in corpus/<harness>/.
#  - Every build with tests: <harness>_replay, the harness with a main that feeds it each corpus
#    file once (replay_main.cc), run by ctest as fuzz_replay_<harness>.
#  - -DFOOTFALL_FUZZ=ON with clang (everything built with -fsanitize=address,fuzzer-no-link):
#    also <harness>_fuzz, the libFuzzer binary (run as in BENCHMARKS.md, "Fuzzing").
function(footfall_fuzz_harness name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name}_replay replay_main.cc ${name}_fuzz.cc ${ARG_SOURCES})
  target_link_libraries(${name}_replay PRIVATE ${ARG_LIBRARIES})
  add_test(NAME fuzz_replay_${name} COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 300)
  if(FOOTFALL_FUZZ)
    add_executable(${name}_fuzz ${name}_fuzz.cc ${ARG_SOURCES})
    target_link_libraries(${name}_fuzz PRIVATE ${ARG_LIBRARIES})
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

footfall_fuzz_harness(problem_file LIBRARIES footfall_cito)
footfall_fuzz_harness(plan_reader LIBRARIES footfall_cito)
footfall_fuzz_harness(library_reader LIBRARIES footfall_warmstart)
# The gateway's request check and portfolio are compiled in rather than linked (footfall_gateway_core
# also holds the referee, MuJoCo): the request checks need none of it.
footfall_fuzz_harness(gateway_request SOURCES ${PROJECT_SOURCE_DIR}/gateway/src/portfolio.cc
  ${PROJECT_SOURCE_DIR}/gateway/app/request_check.cc LIBRARIES footfall_cito footfall_services)
target_include_directories(gateway_request_replay PRIVATE ${PROJECT_SOURCE_DIR}/gateway/include ${PROJECT_SOURCE_DIR}/gateway/app)
if(FOOTFALL_FUZZ)
  target_include_directories(gateway_request_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/gateway/include ${PROJECT_SOURCE_DIR}/gateway/app)
endif()
# MCAP logs (issue 15): the reader and the CDR decoder of the stored IDL; seeds from make_mcap_seeds.py.
footfall_fuzz_harness(mcap_reader LIBRARIES footfall_mcap)
