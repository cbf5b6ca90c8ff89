#include "footfall/launch/deployment.h"

#include <sched.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "footfall/services/profiles.h"
#include "footfall/services/tuning.h"

namespace footfall::launch {

namespace {

/// Reads one deployment file's nodes, naming the file and the field in every error.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw DeploymentError(file_ + ": " + field + ": " + what);
  }

  std::string Scalar(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) Fail(field, "must be a single value");
    return node.Scalar();
  }

  double Seconds(const YAML::Node& node, const std::string& field, double min, double max) const {
    const std::string text = Scalar(node, field);
    try {
      size_t used = 0;
      const double value = std::stod(text, &used);
      if (used == text.size() && value >= min && value <= max) return value;
    } catch (const std::exception&) {
    }
    std::ostringstream range;
    range << "must be a number of seconds in [" << min << ", " << max << "], not '" << text << "'";
    Fail(field, range.str());
  }

  bool Bool(const YAML::Node& node, const std::string& field) const {
    const std::string text = Scalar(node, field);
    if (text == "true") return true;
    if (text == "false") return false;
    Fail(field, "must be true or false, not '" + text + "'");
  }

  std::map<std::string, std::string> Environment(const YAML::Node& node, const std::string& field) const {
    if (!node.IsMap()) Fail(field, "must be a map NAME: value");
    std::map<std::string, std::string> env;
    for (const auto& entry : node) {
      const std::string name = Scalar(entry.first, field);
      if (name.empty() || name.find('=') != std::string::npos) Fail(field, "'" + name + "' is not a variable name");
      env[name] = Scalar(entry.second, field + "." + name);
    }
    return env;
  }

  /// Fails on keys not in `known` (a typo would otherwise be ignored silently).
  void OnlyKeys(const YAML::Node& node, const std::string& field, const std::set<std::string>& known) const {
    for (const auto& entry : node) {
      const std::string key = entry.first.Scalar();
      if (known.count(key) == 0) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        Fail(field.empty() ? key : field + "." + key, "unknown field (known: " + list + ")");
      }
    }
  }

  ProcessSpec Process(const YAML::Node& node, const std::string& field) const {
    if (!node.IsMap()) Fail(field, "must be a map with name and command");
    OnlyKeys(node, field, {"name", "command", "args", "environment", "count", "cpus", "restart", "backoff", "optional"});
    ProcessSpec p;
    if (!node["name"]) Fail(field + ".name", "missing");
    p.name = Scalar(node["name"], field + ".name");
    const bool name_ok = !p.name.empty() && std::all_of(p.name.begin(), p.name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    });
    if (!name_ok) Fail(field + ".name", "'" + p.name + "' must be letters, digits, '-' or '_' (it names the log file)");
    if (!node["command"]) Fail(field + ".command", "missing");
    p.command = Scalar(node["command"], field + ".command");
    if (p.command.empty()) Fail(field + ".command", "empty");
    if (const auto args = node["args"]) {
      if (!args.IsSequence()) Fail(field + ".args", "must be a list");
      for (size_t i = 0; i < args.size(); ++i) p.args.push_back(Scalar(args[i], field + ".args[" + std::to_string(i) + "]"));
    }
    if (const auto env = node["environment"]) p.environment = Environment(env, field + ".environment");
    if (const auto count = node["count"]) {
      p.counted = true;
      const std::string text = Scalar(count, field + ".count");
      if (text == "auto") {
        p.count = 0;
      } else {
        try {
          size_t used = 0;
          p.count = std::stoi(text, &used);
          if (used != text.size() || p.count < 1 || p.count > 256) throw std::out_of_range(text);
        } catch (const std::exception&) {
          Fail(field + ".count", "must be auto or a number from 1 to 256, not '" + text + "'");
        }
      }
    }
    if (const auto cpus = node["cpus"]) {
      p.cpus = Scalar(cpus, field + ".cpus");
      if (p.cpus != "per-instance") {
        try {
          (void)services::ParseCpuList(p.cpus);
        } catch (const std::exception& e) {
          Fail(field + ".cpus", "must be per-instance or a CPU list like 0,2-3: " + std::string(e.what()));
        }
      }
    }
    if (const auto restart = node["restart"]) {
      const std::string text = Scalar(restart, field + ".restart");
      if (text == "never") p.restart = RestartPolicy::kNever;
      else if (text == "on-failure") p.restart = RestartPolicy::kOnFailure;
      else if (text == "always") p.restart = RestartPolicy::kAlways;
      else Fail(field + ".restart", "must be never, on-failure or always, not '" + text + "'");
    }
    if (const auto backoff = node["backoff"]) {
      if (!backoff.IsMap()) Fail(field + ".backoff", "must be a map {initial: S, max: S}");
      OnlyKeys(backoff, field + ".backoff", {"initial", "max"});
      if (backoff["initial"]) p.backoff_initial_s = Seconds(backoff["initial"], field + ".backoff.initial", 0.0, 3600.0);
      if (backoff["max"]) p.backoff_max_s = Seconds(backoff["max"], field + ".backoff.max", 0.0, 3600.0);
      if (p.backoff_max_s < p.backoff_initial_s) Fail(field + ".backoff.max", "is below backoff.initial");
    }
    if (const auto optional = node["optional"]) p.optional = Bool(optional, field + ".optional");
    return p;
  }

 private:
  std::string file_;
};

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

/// {host}: FOOTFALL_HOST if set (hosts that share a name, e.g. network namespaces), else the host name.
std::string HostName() {
  if (const char* host = std::getenv("FOOTFALL_HOST"); host != nullptr && *host != '\0') return host;
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "host";
  return name;
}

}  // namespace

std::string RestartPolicyName(RestartPolicy policy) {
  switch (policy) {
    case RestartPolicy::kNever: return "never";
    case RestartPolicy::kOnFailure: return "on-failure";
    case RestartPolicy::kAlways: return "always";
  }
  return "?";
}

Deployment ParseDeployment(const std::string& text, const std::string& file) {
  const Reader r(file);
  std::string expanded;
  try {
    expanded = services::SubstituteEnvironment(text, file);
  } catch (const std::runtime_error& e) {
    throw DeploymentError(e.what());
  }
  YAML::Node root;
  try {
    root = YAML::Load(expanded);
  } catch (const YAML::Exception& e) {
    throw DeploymentError(file + ": not YAML: " + e.what());
  }
  if (!root.IsMap()) r.Fail("(top)", "must be a map with a processes list");
  r.OnlyKeys(root, "", {"domain", "profile", "environment", "log_dir", "stop_timeout", "processes"});
  Deployment d;
  d.file = file;
  if (root["domain"]) {
    d.domain = r.Scalar(root["domain"], "domain");
    int domain = -1;
    try {
      size_t used = 0;
      domain = std::stoi(d.domain, &used);
      if (used != d.domain.size()) domain = -1;
    } catch (const std::exception&) {
    }
    if (domain < 0 || domain > 232) r.Fail("domain", "must be a DDS domain id from 0 to 232, not '" + d.domain + "'");
  }
  if (root["profile"]) d.profile = r.Scalar(root["profile"], "profile");
  if (root["environment"]) d.environment = r.Environment(root["environment"], "environment");
  if (root["log_dir"]) d.log_dir = r.Scalar(root["log_dir"], "log_dir");
  if (root["stop_timeout"]) d.stop_timeout_s = r.Seconds(root["stop_timeout"], "stop_timeout", 0.1, 600.0);
  const auto processes = root["processes"];
  if (!processes) r.Fail("processes", "missing");
  if (!processes.IsSequence() || processes.size() == 0) r.Fail("processes", "must be a non-empty list");
  std::set<std::string> names;
  for (size_t i = 0; i < processes.size(); ++i) {
    const std::string field = "processes[" + std::to_string(i) + "]";
    ProcessSpec p = r.Process(processes[i], field);
    if (!names.insert(p.name).second) r.Fail(field + ".name", "'" + p.name + "' is used twice");
    d.processes.push_back(std::move(p));
  }
  return d;
}

Deployment LoadDeployment(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw DeploymentError(file + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseDeployment(text.str(), file);
}

std::vector<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
      if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  if (cpus.empty()) cpus.push_back(0);
  return cpus;
}

std::string FindExecutable(const std::string& command, const std::vector<std::string>& search_dirs) {
  namespace fs = std::filesystem;
  auto executable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0;
  };
  if (command.find('/') != std::string::npos) return executable(command) ? command : "";
  for (const auto& dir : search_dirs) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / command;
    if (executable(candidate)) return candidate.string();
  }
  return "";
}

std::vector<Instance> ExpandInstances(const Deployment& deployment, const std::vector<int>& allowed_cpus,
                                      const std::function<std::string(const std::string&)>& find_command) {
  const Reader r(deployment.file);
  std::vector<Instance> instances;
  for (size_t i = 0; i < deployment.processes.size(); ++i) {
    const ProcessSpec& p = deployment.processes[i];
    const std::string field = "processes[" + std::to_string(i) + "]";
    const std::string path = find_command(p.command);
    if (path.empty() && !p.optional)
      r.Fail(field + ".command", "'" + p.command + "' not found (beside footfall-launch or on PATH); "
                                 "optional: true skips a process whose program is not installed");
    std::vector<int> fixed_cpus;
    if (!p.cpus.empty() && p.cpus != "per-instance") {
      fixed_cpus = services::ParseCpuList(p.cpus);
      for (int cpu : fixed_cpus)
        if (std::find(allowed_cpus.begin(), allowed_cpus.end(), cpu) == allowed_cpus.end())
          r.Fail(field + ".cpus", "CPU " + std::to_string(cpu) + " is not one this launcher may run on");
    }
    const int count = p.count == 0 ? static_cast<int>(allowed_cpus.size()) : p.count;
    for (int k = 1; k <= count; ++k) {
      Instance in;
      in.name = p.counted ? p.name + "-" + std::to_string(k) : p.name;
      auto expand = [&](const std::string& text) {
        return Replace(Replace(Replace(text, "{index}", std::to_string(k)), "{name}", in.name), "{host}", HostName());
      };
      in.command = path;
      in.argv.push_back(p.command);
      for (const auto& a : p.args) in.argv.push_back(expand(a));
      in.environment = deployment.environment;
      if (!deployment.domain.empty()) in.environment["FOOTFALL_DOMAIN"] = deployment.domain;
      if (!deployment.profile.empty()) in.environment["FOOTFALL_PROFILE"] = deployment.profile;
      for (const auto& [name, value] : p.environment) in.environment[name] = expand(value);
      if (p.cpus == "per-instance") in.cpus = {allowed_cpus[(k - 1) % allowed_cpus.size()]};
      else in.cpus = fixed_cpus;
      in.restart = p.restart;
      in.backoff_initial_s = p.backoff_initial_s;
      in.backoff_max_s = p.backoff_max_s;
      in.optional = p.optional;
      instances.push_back(std::move(in));
    }
  }
  return instances;
}

}  // namespace footfall::launch
