# footfall_services: the DDS plumbing every Footfall process shares (participant from profiles, the
# topic QoS table, typed writers/readers, signals, logging, heap reserve, common options). The CITO core
# (planners/cito) does not link it and stays free of DDS.
find_package(fastrtps REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_library(footfall_services STATIC
  src/participant.cc
  src/qos.cc
  src/typed_topic.cc
  src/signals.cc
  src/logging.cc
  src/tuning.cc
  src/options.cc
  src/ids.cc
  src/security.cc
  src/profiles.cc
  src/gateway_presence.cc)
# Where profiles.cc finds the profile files (profiles.h): installed beside bin/, else the source tree's.
target_compile_definitions(footfall_services PRIVATE FOOTFALL_SOURCE_PROFILES_DIR="${PROJECT_SOURCE_DIR}/deploy/profiles")
target_include_directories(footfall_services PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Only the core's header-only footfall/cito/text.h (cutting text for messages): no link to the core.
target_include_directories(footfall_services PRIVATE ${PROJECT_SOURCE_DIR}/planners/cito/include)
target_link_libraries(footfall_services PUBLIC footfall_idl fastrtps fastcdr spdlog::spdlog CLI11::CLI11 Threads::Threads)
set_target_properties(footfall_services PROPERTIES POSITION_INDEPENDENT_CODE ON)
