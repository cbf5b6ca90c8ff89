# footfall_gateway_core: the gateway's decisions (portfolio, best-plan choice,
# worker bookkeeping) as plain C++, tested without DDS.
add_library(footfall_gateway_core src/portfolio.cc src/selection.cc src/worker_registry.cc)
target_include_directories(footfall_gateway_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(footfall_gateway_core PUBLIC footfall_cito)
