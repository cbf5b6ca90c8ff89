// Fuzz target: the plan reader (plan/plan.h), which reads workers' results and warm starts.
// Contract: PlanFromJson returns or throws std::runtime_error naming the field; a plan it returns
// is written back and read again to the same JSON (the gateway republishes plans it read).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "footfall/cito/plan/plan.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  footfall::cito::Plan plan;
  try {
    plan = footfall::cito::PlanFromJson(text);
  } catch (const std::runtime_error&) {
    return 0;
  }
  const std::string once = footfall::cito::PlanToJson(plan);
  if (footfall::cito::PlanToJson(footfall::cito::PlanFromJson(once)) != once) std::abort();
  return 0;
}
