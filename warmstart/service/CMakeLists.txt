# footfall-warmstart: the warm-start generator process (DDS) around footfall_warmstart (no DDS).
add_executable(footfall-warmstart main.cc warmstart_service.cc)
target_link_libraries(footfall-warmstart PRIVATE footfall_warmstart footfall_referee footfall_services)
