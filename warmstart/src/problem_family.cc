#include "footfall/warmstart/problem_family.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "footfall/cito/transcription/problem_file.h"

namespace footfall::warmstart {

namespace {

namespace fs = std::filesystem;

std::string Format(double v, int digits = 12) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// Walks `path` from `root` to an existing scalar/null entry; throws naming the missing segment.
YAML::Node Lookup(const YAML::Node& root, const std::string& path) {
  if (path.empty()) throw std::invalid_argument("empty path");
  YAML::Node cur;
  cur.reset(root);
  std::string walked;
  size_t pos = 0;
  while (pos <= path.size()) {
    const size_t dot = path.find('.', pos);
    const std::string seg = path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    pos = dot == std::string::npos ? path.size() + 1 : dot + 1;
    const size_t bracket = seg.find('[');
    const std::string key = seg.substr(0, bracket);
    if (key.empty()) throw std::invalid_argument("empty key in path '" + path + "'");
    const YAML::Node& c = cur;  // const access: a missing key must not be inserted
    if (!c.IsMap() || !c[key].IsDefined())
      throw std::invalid_argument("'" + (walked.empty() ? "" : walked + ".") + key + "' is not in the base problem");
    cur.reset(c[key]);
    walked += (walked.empty() ? "" : ".") + key;
    size_t b = bracket;
    while (b != std::string::npos && b < seg.size()) {
      const size_t close = seg.find(']', b);
      if (seg[b] != '[' || close == std::string::npos)
        throw std::invalid_argument("bad index syntax in '" + seg + "' (expected key[i][j])");
      const std::string idx = seg.substr(b + 1, close - b - 1);
      size_t used = 0;
      int i = -1;
      try {
        i = std::stoi(idx, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != idx.size() || idx.empty() || i < 0)
        throw std::invalid_argument("bad index '" + idx + "' in '" + seg + "'");
      const YAML::Node& s = cur;
      if (!s.IsSequence())
        throw std::invalid_argument("'" + walked + "' is not a list");
      if (static_cast<size_t>(i) >= s.size())
        throw std::invalid_argument("'" + walked + "' has " + std::to_string(s.size()) + " entries, index " +
                                    std::to_string(i) + " is out of range");
      cur.reset(s[i]);
      walked += "[" + idx + "]";
      b = close + 1;
      if (b < seg.size() && seg[b] != '[') throw std::invalid_argument("bad index syntax in '" + seg + "'");
    }
  }
  if (!cur.IsScalar() && !cur.IsNull())
    throw std::invalid_argument("'" + walked + "' is not a number (it is a list or a mapping)");
  return cur;
}

void SetNode(YAML::Node& root, const std::string& path, double value) {
  YAML::Node n = Lookup(root, path);
  // Short decimal text: the emitted problem reads "0.3", not "0.29999999999999999".
  n = Format(value);
}

std::string Emit(const YAML::Node& root) {
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

double Number(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n.IsScalar()) throw FamilyError(file, field, "must be a number");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw FamilyError(file, field, "must be finite");
    return v;
  } catch (const YAML::Exception&) {
    throw FamilyError(file, field, "must be a number, got '" + n.Scalar() + "'");
  }
}

void CheckKeys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& file,
               const std::string& prefix) {
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw FamilyError(file, prefix + k, "unknown field (expected one of: " + list + ")");
    }
  }
}

FamilyParameter ParseParameter(const YAML::Node& n, bool sample, const std::string& file,
                               const std::string& field, const YAML::Node& base) {
  if (!n.IsMap()) throw FamilyError(file, field, "must be a mapping {name, set, " +
                                                     std::string(sample ? "range" : "values") + "}");
  CheckKeys(n, {"name", "set", sample ? "range" : "values"}, file, field + ".");
  FamilyParameter p;
  if (!n["name"] || !n["name"].IsScalar() || n["name"].Scalar().empty())
    throw FamilyError(file, field + ".name", "required (a non-empty string)");
  p.name = n["name"].Scalar();
  if (p.name.find_first_of(",= /") != std::string::npos)
    throw FamilyError(file, field + ".name", "must not contain ',', '=', ' ' or '/' (it goes into labels)");
  const YAML::Node set = n["set"];
  if (!set || !set.IsMap() || set.size() == 0)
    throw FamilyError(file, field + ".set", "required: a mapping path -> offset, e.g. {\"final.q[0]\": 0}");
  for (const auto& kv : set) {
    const std::string path = kv.first.as<std::string>();
    const std::string f = field + ".set[\"" + path + "\"]";
    const double offset = Number(kv.second, file, f);
    try {
      Lookup(base, path);
    } catch (const std::invalid_argument& e) {
      throw FamilyError(file, f, e.what());
    }
    p.set.emplace_back(path, offset);
  }
  if (sample) {
    const YAML::Node r = n["range"];
    if (!r || !r.IsSequence() || r.size() != 2)
      throw FamilyError(file, field + ".range", "required in sample mode: [lo, hi]");
    p.lo = Number(r[0], file, field + ".range[0]");
    p.hi = Number(r[1], file, field + ".range[1]");
    if (!(p.lo <= p.hi)) throw FamilyError(file, field + ".range", "lo must not exceed hi");
  } else {
    const YAML::Node v = n["values"];
    if (!v || !v.IsSequence() || v.size() == 0)
      throw FamilyError(file, field + ".values", "required in grid mode: a non-empty list of numbers");
    for (size_t i = 0; i < v.size(); ++i)
      p.values.push_back(Number(v[i], file, field + ".values[" + std::to_string(i) + "]"));
  }
  return p;
}

// Builds one problem from parameter values (same order as family.parameters).
FamilyProblem Instantiate(const ProblemFamily& family, const YAML::Node& base, const std::vector<double>& values,
                          const std::string& field) {
  YAML::Node root = YAML::Clone(base);
  FamilyProblem out;
  for (size_t i = 0; i < values.size(); ++i) {
    const FamilyParameter& p = family.parameters[i];
    out.label += (i ? "," : "") + p.name + "=" + Format(values[i], 6);
    out.values.emplace_back(p.name, values[i]);
    for (const auto& [path, offset] : p.set) SetNode(root, path, values[i] + offset);
  }
  out.problem_yaml = Emit(root);
  try {
    cito::ParseProblem(out.problem_yaml, family.name + " " + out.label);
  } catch (const cito::ProblemError& e) {
    throw FamilyError(family.file, field + " (" + out.label + ")", std::string("the problem is invalid: ") + e.what());
  }
  return out;
}

}  // namespace

std::string SetYamlPath(const std::string& yaml_text, const std::string& path, double value) {
  YAML::Node root = YAML::Load(yaml_text);
  SetNode(root, path, value);
  return Emit(root);
}

ProblemFamily ParseFamily(const std::string& yaml_text, const std::string& file, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw FamilyError(file, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw FamilyError(file, "(top level)", "must be a mapping with base, name and grid or sample");
  CheckKeys(root, {"base", "name", "grid", "sample", "parameters"}, file, "");
  ProblemFamily f;
  f.file = file;
  if (!root["name"] || !root["name"].IsScalar() || root["name"].Scalar().empty())
    throw FamilyError(file, "name", "required (a non-empty string)");
  f.name = root["name"].Scalar();
  if (!root["base"] || !root["base"].IsScalar()) throw FamilyError(file, "base", "required: the base problem file");
  fs::path base = root["base"].Scalar();
  if (base.is_relative()) base = fs::path(base_dir) / base;
  f.base_path = base.lexically_normal().string();
  {
    std::ifstream in(f.base_path);
    if (!in) throw FamilyError(file, "base", "cannot read '" + f.base_path + "'");
    std::stringstream s;
    s << in.rdbuf();
    f.base_yaml = s.str();
  }
  YAML::Node base_node;
  bool quadruped = false;
  try {
    quadruped = cito::ParseProblem(f.base_yaml, f.base_path).quadruped != nullptr;
    base_node = YAML::Load(f.base_yaml);
  } catch (const std::exception& e) {
    throw FamilyError(file, "base", "'" + f.base_path + "' is not a valid problem: " + e.what());
  }
  // The library's features and adaptation are the planar models' (docs/warmstart.md): refused
  // here, before any solve, not after each.
  if (quadruped)
    throw FamilyError(file, "base", "'" + f.base_path + "' is a quadruped problem; the library holds the planar models only");

  const bool has_grid = static_cast<bool>(root["grid"]), has_sample = static_cast<bool>(root["sample"]);
  if (has_grid == has_sample) throw FamilyError(file, "grid", "exactly one of grid or sample is required");
  f.sample = has_sample;
  YAML::Node list;
  std::string list_field;
  if (has_grid) {
    if (root["parameters"]) throw FamilyError(file, "parameters", "only with sample (a grid lists its parameters)");
    list = root["grid"];
    list_field = "grid";
  } else {
    const YAML::Node s = root["sample"];
    if (!s.IsMap()) throw FamilyError(file, "sample", "must be a mapping {count, seed}");
    CheckKeys(s, {"count", "seed"}, file, "sample.");
    const double count = s["count"] ? Number(s["count"], file, "sample.count") : -1;
    if (count < 1 || count > 10000 || count != std::floor(count))
      throw FamilyError(file, "sample.count", "required: an integer in [1, 10000]");
    f.count = static_cast<int>(count);
    const double seed = s["seed"] ? Number(s["seed"], file, "sample.seed") : 0;
    if (seed < 0 || seed > 4294967295.0 || seed != std::floor(seed))
      throw FamilyError(file, "sample.seed", "must be a non-negative integer");
    f.seed = static_cast<unsigned>(seed);
    list = root["parameters"];
    list_field = "parameters";
  }
  if (!list || !list.IsSequence() || list.size() == 0)
    throw FamilyError(file, list_field, "required: a non-empty list of parameters");
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string field = list_field + "[" + std::to_string(i) + "]";
    f.parameters.push_back(ParseParameter(list[i], f.sample, file, field, base_node));
    if (!names.insert(f.parameters.back().name).second)
      throw FamilyError(file, field + ".name", "duplicate parameter name '" + f.parameters.back().name + "'");
  }
  size_t total = f.sample ? f.count : 1;
  for (const auto& p : f.parameters) {
    total *= f.sample ? 1 : p.values.size();
    if (total > 10000) throw FamilyError(file, list_field, "more than 10000 problems");
  }
  return f;
}

ProblemFamily LoadFamilyFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FamilyError(path, "(file)", "cannot read the family file");
  std::stringstream s;
  s << in.rdbuf();
  return ParseFamily(s.str(), path, fs::path(path).parent_path().string());
}

std::vector<FamilyProblem> ExpandFamily(const ProblemFamily& family) {
  const YAML::Node base = YAML::Load(family.base_yaml);
  std::vector<FamilyProblem> out;
  std::set<std::string> labels;
  auto add = [&](FamilyProblem p, const std::string& field) {
    if (!labels.insert(p.label).second)
      throw FamilyError(family.file, field, "two problems share the label '" + p.label + "' (repeated values?)");
    out.push_back(std::move(p));
  };
  const size_t np = family.parameters.size();
  if (family.sample) {
    std::mt19937 rng(family.seed);  // mt19937's output sequence is fixed by the standard
    for (int k = 0; k < family.count; ++k) {
      std::vector<double> v(np);
      for (size_t i = 0; i < np; ++i) {
        const FamilyParameter& p = family.parameters[i];
        const double u = static_cast<double>(rng()) / 4294967296.0;
        v[i] = std::round((p.lo + u * (p.hi - p.lo)) * 1e4) / 1e4;
      }
      add(Instantiate(family, base, v, "sample"), "sample");
    }
    return out;
  }
  // Cartesian product, the first parameter varying slowest.
  std::vector<size_t> idx(np, 0);
  while (true) {
    std::vector<double> v(np);
    for (size_t i = 0; i < np; ++i) v[i] = family.parameters[i].values[idx[i]];
    add(Instantiate(family, base, v, "grid"), "grid");
    size_t i = np;
    while (i > 0 && ++idx[i - 1] == family.parameters[i - 1].values.size()) idx[--i] = 0;
    if (i == 0) break;
  }
  return out;
}

}  // namespace footfall::warmstart
