#include "dds_test_util.h"

#include "process.h"

#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <sys/wait.h>
#include <thread>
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

std::vector<std::string> OrphanPortFiles(int domain) {
  // RTPS well-known ports (also used for shared-memory port ids): 7400 + 250 * domain + offset.
  const int first = 7400 + 250 * domain, last = first + 249;
  std::vector<std::string> orphans;
  const auto files = FastDdsShmFiles();
  for (const auto& name : files) {
    int port = 0;
    char rest = 0;
    if (std::sscanf(name.c_str(), "fastrtps_port%d%c", &port, &rest) != 1) continue;  // skips "_el" etc.
    if (port < first || port > last) continue;
    if (std::find(files.begin(), files.end(), name + "_el") == files.end()) orphans.push_back(name);
  }
  return orphans;
}

int CleanSharedMemory(int domain) {
  int code = -1;
  try {
    testing_support::Process clean({FASTDDS_TOOL, "shm", "clean"});
    int status = 0;
    if (clean.Wait(std::chrono::milliseconds(10000), &status)) code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  } catch (const std::exception&) {
  }
  for (const auto& port : OrphanPortFiles(domain)) {
    std::error_code ec;
    std::filesystem::remove("/dev/shm/" + port, ec);
    std::filesystem::remove("/dev/shm/sem." + port + "_mutex", ec);
  }
  return code;
}

std::vector<std::string> FastDdsShmFiles() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0) names.push_back(name);
  }
  return names;
}

}  // namespace footfall::test
