#include "footfall/gateway/request_store.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "footfall/cito/text.h"

namespace footfall::gateway {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ToJson(const StoredRequest& r) {
  return json{{"request_id", r.request_id},
              {"client_id", r.client_id},
              {"problem_name", r.problem_name},
              {"problem_yaml", r.problem_yaml},
              {"warm_start_json", r.warm_start_json},
              {"deadline_s", r.deadline_s},
              {"improve_after_deadline", r.improve_after_deadline},
              {"strategies", r.strategies},
              {"backends", r.backends},
              {"seeds_per_variant", r.seeds_per_variant},
              {"submitted_unix_ns", r.submitted_unix_ns},
              {"received_unix_ns", r.received_unix_ns}}
      .dump();
}

namespace {
template <class T>
void Read(const json& j, const char* field, T& out) {
  auto it = j.find(field);
  if (it == j.end()) throw std::invalid_argument(std::string(field) + ": missing");
  try {
    out = it->get<T>();
  } catch (const json::exception&) {
    throw std::invalid_argument(std::string(field) + ": has the wrong type (" + it->type_name() + ")");
  }
}
}  // namespace

StoredRequest StoredRequestFromJson(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("not a JSON object");
  StoredRequest r;
  Read(j, "request_id", r.request_id);
  Read(j, "client_id", r.client_id);
  Read(j, "problem_name", r.problem_name);
  Read(j, "problem_yaml", r.problem_yaml);
  Read(j, "warm_start_json", r.warm_start_json);
  Read(j, "deadline_s", r.deadline_s);
  Read(j, "improve_after_deadline", r.improve_after_deadline);
  Read(j, "strategies", r.strategies);
  Read(j, "backends", r.backends);
  Read(j, "seeds_per_variant", r.seeds_per_variant);
  Read(j, "submitted_unix_ns", r.submitted_unix_ns);
  Read(j, "received_unix_ns", r.received_unix_ns);
  if (r.request_id.empty()) throw std::invalid_argument("request_id: empty");
  return r;
}

fs::path RequestStore::PathOf(const std::string& request_id) const {
  std::string safe;
  for (char c : request_id) safe += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  // The hash keeps ids apart that the file-safe spelling would merge ("a/b" and "a_b").
  return dir_ / (safe + "-" + cito::Fnv1a64Hex(request_id) + ".request");
}

void RequestStore::Save(const StoredRequest& r) const {
  const fs::path path = PathOf(r.request_id);
  const fs::path tmp = path.string() + ".tmp";
  std::error_code ec;
  fs::create_directories(dir_, ec);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << ToJson(r);
    if (!out.flush()) throw std::runtime_error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, path, ec);  // atomic: a crash leaves no file or the whole one
  if (ec) throw std::runtime_error(path.string() + ": " + ec.message());
}

void RequestStore::Remove(const std::string& request_id) const {
  std::error_code ec;
  fs::remove(PathOf(request_id), ec);
}

RequestStore::Loaded RequestStore::LoadAll() const {
  Loaded out;
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    if (e.path().extension() != ".request") continue;
    try {
      std::ifstream in(e.path(), std::ios::binary);
      std::stringstream text;
      text << in.rdbuf();
      StoredRequest r = StoredRequestFromJson(text.str());
      if (PathOf(r.request_id) != e.path()) throw std::invalid_argument("request_id: does not match the file name");
      out.requests.push_back(std::move(r));
    } catch (const std::exception& ex) {
      out.errors.push_back(e.path().string() + ": " + ex.what());
    }
  }
  std::sort(out.requests.begin(), out.requests.end(),
            [](const StoredRequest& a, const StoredRequest& b) { return a.received_unix_ns < b.received_unix_ns; });
  return out;
}

}  // namespace footfall::gateway
