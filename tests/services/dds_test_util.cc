#include "dds_test_util.h"


#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <unistd.h>

namespace footfall::test {

std::string UniquePartition(const std::string& what) {
  const auto ns = std::chrono::steady_clock::now().time_since_epoch().count();
  return "footfall-test-" + what + "-" + std::to_string(::getpid()) + "-" + std::to_string(ns);
}

void DisableIntraprocessDelivery() {
  eprosima::fastrtps::LibrarySettingsAttributes settings;
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
}

std::string PlanLikeJson(size_t bytes, unsigned seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> value(-50.0, 50.0);
  std::string text = "{\n \"model\": \"planar_hopper\",\n \"status\": \"solved\",\n"
                     " \"message\": \"0 \\u2264 \\u03c6 \\u22a5 \\u03bb \\u2265 0 — μ λn ≥ |λt|\",\n \"trajectory\": [";
  char number[32];
  for (int k = 0; text.size() < bytes; ++k) {
    text += k == 0 ? "\n  {\"t\": " : ",\n  {\"t\": ";
    std::snprintf(number, sizeof number, "%.17g", 0.02 * k);
    text += number;
    for (const char* field : {"q", "v", "u", "lambda_n", "lambda_t", "phi"}) {
      text += ", \"";
      text += field;
      text += "\": [";
      for (int i = 0; i < 5; ++i) {
        std::snprintf(number, sizeof number, "%.17g", value(random));
        if (i > 0) text += ", ";
        text += number;
      }
      text += "]";
    }
    text += "}";
  }
  text += "\n ]\n}\n";
  return text;
}

msg::JobResult MakeJobResult(const std::string& job_id, std::string plan_json) {
  msg::JobResult result;
  result.job_id(job_id);
  result.schema_version(msg::CURRENT_SCHEMA_VERSION);
  result.request_id("request-" + job_id);
  result.variant_index(3);
  result.worker_id("worker-a");
  result.attempt(1);
  result.strategy(msg::STRATEGY_FB);
  result.backend(msg::BACKEND_NLOPT);
  result.seed(424242);
  result.status(msg::SOLVE_ACCEPTABLE);
  result.message("acceptable: tolerance 1e-6 reached");
  result.cost(12.812345678901234);
  result.iterations(184);
  result.solve_time_s(0.215);
  msg::PlanCheckNumbers check;
  check.dynamics_residual(3.5e-9);
  check.complementarity_violation(7.25e-8);
  check.penetration(0.0);
  check.friction_violation(1e-12);
  check.negative_normal_impulse(0.0);
  check.valid(true);
  result.check(check);
  result.plan_json(std::move(plan_json));
  result.finished_unix_ns(1'734'000'000'123'456'789ull);
  return result;
}

bool PingUntilAnswered(EchoClient& client, int pings) {
  using namespace std::chrono_literals;
  for (int ping = 0; ping < pings; ++ping) {
    if (!client.requests.WriteFinal(MakeJobResult("ping/" + std::to_string(ping), "{}"))) return false;
    const auto deadline = std::chrono::steady_clock::now() + 500ms;
    while (std::chrono::steady_clock::now() < deadline)
      if (auto reply = client.replies.Take(100ms); reply && reply->data.job_id().rfind("ping/", 0) == 0) {
        while (client.replies.Take(100ms)) {  // drain later pongs
        }
        return true;
      }
  }
  return false;
}

}  // namespace footfall::test
