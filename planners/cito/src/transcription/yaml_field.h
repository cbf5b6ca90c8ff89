#pragma once
/// @file yaml_field.h
/// @brief Private to the problem-file parsers (problem_file.cc, quadruped_problem_file.cc): a
/// YAML node with its dotted path, so that every error names its field (ProblemError).

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <map>
#include <set>
#include <string>

#include "footfall/cito/text.h"
#include "footfall/cito/transcription/problem_file.h"

namespace footfall::cito::problem_yaml {

inline std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

/// A YAML node with its dotted path, so that every error names its field.
struct Field {
  YAML::Node node;
  std::string path;

  bool has(const std::string& key) const { return node && node.IsMap() && node[key]; }
  Field operator[](const std::string& key) const { return {node[key], path.empty() ? key : path + "." + key}; }
  Field at(size_t i) const { return {node[i], path + "[" + std::to_string(i) + "]"}; }

  [[noreturn]] void fail(const std::string& message) const { throw ProblemError(path, message); }
  /// A field that is read must be there (yaml-cpp would throw "invalid node", which names nothing).
  void require() const {
    if (!node) fail("missing required field");
  }

  void expect_map(const std::set<std::string>& allowed) const {
    require();
    if (!node.IsMap()) fail("expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail("expected field names, got a " + std::string(kv.first.IsMap() ? "mapping" : "list"));
      const std::string key = kv.first.as<std::string>();
      // yaml-cpp keeps the first of two equal keys and drops the second silently.
      if (!seen.insert(key).second) (*this)[key].fail("duplicate key");
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Field{YAML::Node(), (path.empty() ? "" : path + ".") + Excerpt(key)}.fail("unknown field (expected one of: " +
                                                                            list + ")");
      }
    }
  }
  double number() const {
    require();
    if (!node.IsScalar()) fail("expected a number");
    double v;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail("expected a number, got '" + Excerpt(node.as<std::string>()) + "'");
    }
    if (!std::isfinite(v)) fail("must be finite, got " + Excerpt(node.as<std::string>()));
    if (std::abs(v) > kMaxMagnitude)
      fail("must be within +-" + Number(kMaxMagnitude) + " (docs/problem_file.md), got " + Number(v));
    return v;
  }
  double number_or(double fallback) const { return node ? number() : fallback; }
  bool boolean() const {
    require();
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) fail("expected true or false");
    return value;
  }
  int integer() const {
    const double v = number();
    if (v != std::floor(v) || std::abs(v) > 1e9) fail("expected an integer");
    return static_cast<int>(v);
  }
  std::string text() const {
    require();
    if (!node.IsScalar()) fail("expected a string");
    return node.as<std::string>();
  }
  /// Index of the option the text names; otherwise fails with "expected a or b, got 'x'".
  int choice(std::initializer_list<const char*> options) const {
    const std::string value = text();
    std::string list;
    int i = 0;
    for (const char* o : options) {
      if (value == o) return i;
      list += (i == 0 ? "" : i + 1 == static_cast<int>(options.size()) ? " or " : ", ") + std::string(o);
      ++i;
    }
    fail("expected " + list + ", got '" + Excerpt(value) + "'");
  }
  /// A list of `size` numbers; null entries become NaN when `allow_null`.
  Eigen::VectorXd vector(int size, bool allow_null) const {
    require();
    if (!node.IsSequence()) fail("expected a list of " + std::to_string(size) + " numbers");
    if (static_cast<int>(node.size()) != size)
      fail("expected " + std::to_string(size) + " entries, got " + std::to_string(node.size()));
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) {
      Field e = at(i);
      if (allow_null && (e.node.IsNull() || (e.node.IsScalar() && e.node.as<std::string>() == "null")))
        v[i] = NAN;
      else
        v[i] = e.number();
    }
    return v;
  }
};

using ParameterTable = std::map<std::string, double*>;

inline void ApplyParameters(const Field& f, const ParameterTable& table) {
  if (!f.node || f.node.IsNull()) return;
  std::set<std::string> names;
  for (const auto& kv : table) names.insert(kv.first);
  f.expect_map(names);
  for (const auto& [name, slot] : table)
    if (f.has(name)) *slot = f[name].number();
}

inline void RequirePositive(const Field& parameters, std::initializer_list<std::pair<const char*, double>> values) {
  for (const auto& [key, value] : values)
    if (!(value > 0)) parameters[key].fail("must be positive, got " + Number(value));
}

/// min < max, or the error names min ("need pitch_min < pitch_max, got 1 and -1").
inline void RequireOrdered(const Field& parameters, const std::string& min_key, double min, const std::string& max_key,
                    double max) {
  if (!(min < max))
    parameters[min_key].fail("need " + min_key + " < " + max_key + ", got " + Number(min) + " and " + Number(max));
}

inline YAML::Node LoadYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ProblemError(source, "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                                   std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

/// terrain: {edge_radius, ground, boxes}, the part the planar and the 3-D terrain share: the
/// rounded edges' radius, whether there is ground (false: only the boxes, stepping stones with no
/// floor between them), and the boxes, each a mapping of `keys` (the last "height") within +-1e4
/// m, standing on the ground when there is one. `read(entry, radius)` reads one box. Returns
/// {ground, radius}.
template <class ReadBox>
std::pair<bool, double> ReadTerrainSection(const Field& t, const std::set<std::string>& keys, ReadBox read) {
  t.expect_map({"edge_radius", "boxes", "ground"});
  const bool ground = t.has("ground") ? t["ground"].boolean() : true;
  // Radius of the boxes' rounded top edges: the terrain's distance is exact and C^1 outside a box
  // for any r > 0 (terrain.h); below 1 mm the curvature 1/r makes the NLP stiff.
  const double r = t["edge_radius"].number_or(0.01);
  if (!(r >= 1e-3 && r <= 1.0)) t["edge_radius"].fail("must be in [0.001, 1] m, got " + Number(r));
  size_t boxes = 0;
  if (t.has("boxes")) {
    const Field b = t["boxes"];
    if (!b.node.IsSequence()) b.fail("expected a list");
    if (b.node.size() > 1000) b.fail("at most 1000 boxes");
    for (size_t i = 0; i < b.node.size(); ++i, ++boxes) {
      const Field e = b.at(i);
      e.expect_map(keys);
      for (const std::string& key : keys)
        if (std::abs(e[key].number()) > 1e4) e[key].fail("must be within +-1e4 m, got " + Number(e[key].number()));
      if (ground && !(e["height"].number() > 0.0))
        e["height"].fail("must be positive (a box stands on the ground), got " + Number(e["height"].number()));
      read(e, r);
    }
  }
  if (!ground && boxes == 0) t["ground"].fail("false needs at least one box: there is nothing to stand on");
  return {ground, r};
}

/// solver.{strategy, backend, linear_solver, max_iterations, hessian, time_limit, tolerance}
/// (problem_file.cc); the caller checks the keys it allows.
void ReadSolveSettings(const Field& sv, SolveSettings& st);

/// contact.phases: `rows` lists of durations alternating stance, swing, ... from t = 0 (59.9),
/// as a schedule of `steps` per row (ScheduleFromPhases); `per` says what a row is for errors
/// ("per contact (2)").
std::vector<std::vector<bool>> ReadContactPhases(const Field& phases, int rows, const std::string& per, int steps,
                                                double dt);

/// The rest of a problem file whose model is "quadruped" (quadruped_problem_file.cc).
ProblemDefinition ParseQuadrupedProblem(const Field& root);

}  // namespace footfall::cito::problem_yaml
