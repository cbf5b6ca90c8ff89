# footfall_gateway_core: the gateway's decisions (portfolio, best-plan choice,
# worker bookkeeping) as plain C++, tested without DDS.
# The referee's verdict (referee_verdict.cc) runs MuJoCo through footfall_referee, still no DDS.
# Which gateway answers (election.cc) and the accepted requests on disk (request_store.cc) too.
add_library(footfall_gateway_core src/portfolio.cc src/selection.cc src/worker_registry.cc src/referee_verdict.cc
  src/election.cc src/request_store.cc)
target_include_directories(footfall_gateway_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(footfall_gateway_core PUBLIC footfall_cito footfall_referee PRIVATE nlohmann_json::nlohmann_json)

# footfall-gateway: the process (DDS) around the decisions above.
add_executable(footfall-gateway app/main.cc app/gateway_service.cc app/request_check.cc app/warm_start_client.cc)
target_link_libraries(footfall-gateway PRIVATE footfall_gateway_core footfall_services nlohmann_json::nlohmann_json)

# footfall: the command-line client; footfall-follow: an example online consumer.
add_executable(footfall client/main.cc)
target_link_libraries(footfall PRIVATE footfall_cito footfall_services nlohmann_json::nlohmann_json)
add_executable(footfall-follow follow/main.cc)
target_link_libraries(footfall-follow PRIVATE footfall_cito footfall_services)
