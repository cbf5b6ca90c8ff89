/// @file plan.cc
/// @brief plan.json: writing and reading a solved contact plan (plan.h).
///
/// Layout (one object, keys in this order):
///   model, status, message, strategy, solver, contact_phases (only when given), cost, dt, integrator, input_interpolation, iterations,
///   solve_time_s,
///   solver_complementarity, solver_complementarity_product, endgame, endgame_time_s,
///   complementarity_residual, complementarity_violation, dynamics_residual, penetration, friction_violation,
///   negative_normal_impulse, swept_penetration, kinematic_violation, stance_slip, valid   (PlanCheck, flattened so a person reads it directly)
///   stationarity, biactive_pairs, stationarity_method, multipliers_unique,
///   stages:     [{parameter, status, iterations, objective, complementarity, solve_time_s}],
///   trajectory: [{t, q, v, u, lambda_n, lambda_t, phi, contact_point, contact_normal,
///                 contact_impulse}], the last three [[x, z] or [x, y, z] per contact] (plan.h),
///   flight_energy: [{t_start, t_end, error}].
/// Doubles are written in shortest round-trip form; NaN and +-inf (which JSON cannot
/// hold) are written as null and read back as NaN.

#include "footfall/cito/plan/plan.h"

#include <nlohmann/json.hpp>
#include <simdjson.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace footfall::cito {
namespace {

using OJson = nlohmann::ordered_json;  // keeps the field order above for readers

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------
// Writing

OJson Number(double x) { return std::isfinite(x) ? OJson(x) : OJson(nullptr); }

OJson Numbers(const Eigen::VectorXd& v) {
  OJson a = OJson::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(Number(v[i]));
  return a;
}

OJson Points(const std::vector<Eigen::VectorXd>& v) {
  OJson a = OJson::array();
  for (const auto& p : v) a.push_back(Numbers(p));
  return a;
}

// ---------------------------------------------------------------------------------------
// Reading. Every error is "plan: <path>: <what>".
//
// simdjson, not nlohmann: the gateway parses every result's plan to re-verify it, on the path
// from result to best plan. Measured on this machine, warm: 2.8 kB plan 28.6 -> 3.8 us,
// 16 kB (hopper_platform) 166 -> 24 us; a 300 kB plan took ~3 ms with nlohmann.

using Element = simdjson::dom::element;
using simdjson::dom::element_type;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("plan: " + path + ": " + what);
}

std::string Join(const std::string& parent, const std::string& key) {
  if (key.empty()) return parent;
  return parent.empty() ? key : parent + "." + key;
}

// Where a value sits: its object's path and its key. Made into a string only for an error
// message, so that reading a plan allocates no path per field.
struct Where {
  const std::string& parent;
  const char* key;
  std::string str() const { return Join(parent, key); }
};

[[noreturn]] void Fail(const Where& where, const std::string& what) { Fail(where.str(), what); }

const char* TypeName(const Element& j) {
  switch (j.type()) {
    case element_type::ARRAY: return "array";
    case element_type::OBJECT: return "object";
    case element_type::INT64:
    case element_type::UINT64:
    case element_type::DOUBLE: return "number";
    case element_type::STRING: return "string";
    case element_type::BOOL: return "boolean";
    case element_type::NULL_VALUE: return "null";
  }
  return "value";
}

bool IsNumber(const Element& j) {
  const element_type t = j.type();
  return t == element_type::INT64 || t == element_type::UINT64 || t == element_type::DOUBLE;
}

double ToDouble(const Element& j, const Where& path) {
  if (j.is_null()) return kNaN;
  double x;
  if (!IsNumber(j) || j.get_double().get(x)) Fail(path, std::string("expected a number, got ") + TypeName(j));
  return x;
}

int ToInt(const Element& j, const Where& path) {
  if (j.type() == element_type::INT64 || j.type() == element_type::UINT64) {
    int64_t x;
    if (j.get_int64().get(x) || x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
      Fail(path, "integer out of range");
    return static_cast<int>(x);
  }
  if (j.type() == element_type::DOUBLE) {
    const double x = j.get_double().value_unsafe();
    if (std::floor(x) == x && std::abs(x) <= std::numeric_limits<int>::max()) return static_cast<int>(x);
  }
  Fail(path, std::string("expected an integer, got ") + TypeName(j));
}

Eigen::VectorXd ToVector(const Element& j, const Where& path) {
  simdjson::dom::array a;
  if (j.get_array().get(a)) Fail(path, std::string("expected an array of numbers, got ") + TypeName(j));
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  Eigen::Index i = 0;
  for (Element e : a) {
    if (e.is_null()) {
      v[i] = kNaN;
    } else if (IsNumber(e)) {
      v[i] = e.get_double().value_unsafe();
    } else {
      Fail(path, "expected an array of numbers, element " + std::to_string(i) + " is " + TypeName(e));
    }
    ++i;
  }
  return v;
}

/// Field `key` of object `obj` (whose path is `parent`), or nullopt when absent.
std::optional<Element> Field(const Element& obj, const std::string& parent, const char* key, bool required) {
  Element e;
  if (obj.get_object().at_key(key).get(e)) {
    if (required) Fail(Where{parent, key}, "missing required field");
    return std::nullopt;
  }
  return e;
}

void ReadDouble(const Element& obj, const std::string& parent, const char* key, bool required, double& out) {
  if (const auto j = Field(obj, parent, key, required)) out = ToDouble(*j, Where{parent, key});
}

void ReadInt(const Element& obj, const std::string& parent, const char* key, int& out) {
  if (const auto j = Field(obj, parent, key, false)) out = ToInt(*j, Where{parent, key});
}

void ReadString(const Element& obj, const std::string& parent, const char* key, bool required, std::string& out) {
  if (const auto j = Field(obj, parent, key, required)) {
    std::string_view v;
    if (j->get_string().get(v)) Fail(Where{parent, key}, std::string("expected a string, got ") + TypeName(*j));
    out = v;
  }
}

void ReadBool(const Element& obj, const std::string& parent, const char* key, bool& out) {
  if (const auto j = Field(obj, parent, key, false)) {
    if (j->get_bool().get(out)) Fail(Where{parent, key}, std::string("expected true or false, got ") + TypeName(*j));
  }
}

void ReadVector(const Element& obj, const std::string& parent, const char* key, bool required, Eigen::VectorXd& out) {
  if (const auto j = Field(obj, parent, key, required)) out = ToVector(*j, Where{parent, key});
}

simdjson::dom::array ExpectArray(const Element& j, const std::string& path) {
  simdjson::dom::array a;
  if (j.get_array().get(a)) Fail(path, std::string("expected an array, got ") + TypeName(j));
  return a;
}

// An optional array of world points or vectors, [x, z] (planar) or [x, y, z] (spatial), all of one
// size.
void ReadPoints(const Element& obj, const std::string& parent, const char* key, std::vector<Eigen::VectorXd>& out) {
  const auto j = Field(obj, parent, key, false);
  if (!j) return;
  const std::string path = Join(parent, key);
  size_t i = 0;
  for (Element e : ExpectArray(*j, path)) {
    const std::string at = path + "[" + std::to_string(i++) + "]";
    const Eigen::VectorXd v = ToVector(e, Where{at, ""});
    if (v.size() != 2 && v.size() != 3)
      Fail(at, "expected [x, z] or [x, y, z], got " + std::to_string(v.size()) + " numbers");
    if (!out.empty() && out.front().size() != v.size())
      Fail(at, "has " + std::to_string(v.size()) + " numbers, entry 0 has " + std::to_string(out.front().size()));
    out.push_back(v);
  }
}

void ExpectObject(const Element& j, const std::string& path) {
  if (!j.is_object()) Fail(path, std::string("expected an object, got ") + TypeName(j));
}

std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

std::string PlanToJson(const Plan& plan, int indent) {
  OJson j = OJson::object();
  j["model"] = plan.model;
  j["status"] = plan.status;
  j["message"] = plan.message;
  j["strategy"] = plan.strategy;
  j["solver"] = plan.solver;
  if (!plan.contact_phases.empty()) {
    OJson phases = OJson::array();
    for (const auto& c : plan.contact_phases)
      phases.push_back(Numbers(Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size()))));
    j["contact_phases"] = phases;
  }
  j["cost"] = Number(plan.cost);
  j["dt"] = Number(plan.dt);
  j["integrator"] = plan.integrator;
  j["input_interpolation"] = plan.input_interpolation;
  j["iterations"] = plan.iterations;
  j["solve_time_s"] = Number(plan.solve_time_s);
  j["solver_complementarity"] = Number(plan.solver_complementarity);
  j["solver_complementarity_product"] = Number(plan.solver_complementarity_product);
  j["endgame"] = plan.endgame;
  j["endgame_time_s"] = Number(plan.endgame_time_s);
  j["complementarity_residual"] = Number(plan.check.complementarity_residual);
  j["complementarity_violation"] = Number(plan.check.complementarity_violation);
  j["dynamics_residual"] = Number(plan.check.dynamics_residual);
  j["penetration"] = Number(plan.check.penetration);
  j["friction_violation"] = Number(plan.check.friction_violation);
  j["negative_normal_impulse"] = Number(plan.check.negative_normal_impulse);
  j["swept_penetration"] = Number(plan.check.swept_penetration);
  j["kinematic_violation"] = Number(plan.check.kinematic_violation);
  j["stance_slip"] = Number(plan.check.stance_slip);
  j["valid"] = plan.check.valid;
  j["stationarity"] = plan.stationarity;
  j["biactive_pairs"] = plan.biactive_pairs;
  j["stationarity_method"] = plan.stationarity_method;
  j["multipliers_unique"] = plan.multipliers_unique;

  OJson stages = OJson::array();
  for (const auto& s : plan.stages) {
    OJson e = OJson::object();
    e["parameter"] = Number(s.parameter);
    e["status"] = s.status;
    e["iterations"] = s.iterations;
    e["objective"] = Number(s.objective);
    e["complementarity"] = Number(s.complementarity);
    e["solve_time_s"] = Number(s.solve_time_s);
    stages.push_back(std::move(e));
  }
  j["stages"] = std::move(stages);

  OJson traj = OJson::array();
  for (const auto& k : plan.trajectory) {
    OJson e = OJson::object();
    e["t"] = Number(k.t);
    e["q"] = Numbers(k.q);
    e["v"] = Numbers(k.v);
    e["u"] = Numbers(k.u);
    e["lambda_n"] = Numbers(k.lambda_n);
    e["lambda_t"] = Numbers(k.lambda_t);
    e["phi"] = Numbers(k.phi);
    e["contact_point"] = Points(k.contact_point);
    e["contact_normal"] = Points(k.contact_normal);
    e["contact_impulse"] = Points(k.contact_impulse);
    traj.push_back(std::move(e));
  }
  j["trajectory"] = std::move(traj);
  OJson flights = OJson::array();
  for (const auto& f : plan.flight_energy)
    flights.push_back(OJson{{"t_start", Number(f.t_start)}, {"t_end", Number(f.t_end)}, {"error", Number(f.error)}});
  j["flight_energy"] = std::move(flights);
  // Invalid UTF-8 in a message must not make the plan unwritable.
  return j.dump(indent, ' ', false, OJson::error_handler_t::replace);
}

Plan PlanFromJson(const std::string& text) {
  // One parser per thread, reused: it keeps its buffers (sized to the largest plan it has read).
  thread_local simdjson::dom::parser parser;
  Element j;
  if (const auto error = parser.parse(text).get(j))
    throw std::runtime_error(std::string("plan: not valid JSON: ") + simdjson::error_message(error));
  if (!j.is_object()) throw std::runtime_error(std::string("plan: expected a JSON object at the top level, got ") + TypeName(j));

  Plan p;
  ReadString(j, "", "model", false, p.model);
  ReadString(j, "", "status", true, p.status);
  ReadString(j, "", "message", false, p.message);
  ReadString(j, "", "strategy", false, p.strategy);
  ReadString(j, "", "solver", false, p.solver);
  if (const auto phases = Field(j, "", "contact_phases", false)) {
    size_t i = 0;
    for (Element e : ExpectArray(*phases, "contact_phases")) {
      const std::string path = "contact_phases[" + std::to_string(i++) + "]";
      const Eigen::VectorXd d = ToVector(e, Where{path, ""});
      p.contact_phases.emplace_back(d.data(), d.data() + d.size());
    }
  }
  ReadDouble(j, "", "cost", false, p.cost);
  ReadDouble(j, "", "dt", true, p.dt);
  ReadString(j, "", "integrator", false, p.integrator);
  ReadString(j, "", "input_interpolation", false, p.input_interpolation);
  if (p.input_interpolation != "zero_order_hold" && p.input_interpolation != "linear")
    Fail("input_interpolation", "expected zero_order_hold or linear, got '" + p.input_interpolation + "'");
  if (p.integrator != "semi_implicit_euler" && p.integrator != "variational_midpoint" &&
      p.integrator != "newton_euler_trapezoidal")
    Fail("integrator", "expected semi_implicit_euler, variational_midpoint or newton_euler_trapezoidal, got '" +
                           p.integrator + "'");
  ReadInt(j, "", "iterations", p.iterations);
  ReadDouble(j, "", "solve_time_s", false, p.solve_time_s);
  ReadDouble(j, "", "solver_complementarity", false, p.solver_complementarity);
  ReadDouble(j, "", "solver_complementarity_product", false, p.solver_complementarity_product);
  ReadString(j, "", "endgame", false, p.endgame);
  ReadDouble(j, "", "endgame_time_s", false, p.endgame_time_s);
  ReadDouble(j, "", "complementarity_residual", false, p.check.complementarity_residual);
  ReadDouble(j, "", "complementarity_violation", false, p.check.complementarity_violation);
  ReadDouble(j, "", "dynamics_residual", false, p.check.dynamics_residual);
  ReadDouble(j, "", "penetration", false, p.check.penetration);
  ReadDouble(j, "", "friction_violation", false, p.check.friction_violation);
  ReadDouble(j, "", "negative_normal_impulse", false, p.check.negative_normal_impulse);
  ReadDouble(j, "", "swept_penetration", false, p.check.swept_penetration);
  ReadDouble(j, "", "kinematic_violation", false, p.check.kinematic_violation);
  ReadDouble(j, "", "stance_slip", false, p.check.stance_slip);
  ReadBool(j, "", "valid", p.check.valid);
  ReadString(j, "", "stationarity", false, p.stationarity);
  ReadInt(j, "", "biactive_pairs", p.biactive_pairs);
  ReadString(j, "", "stationarity_method", false, p.stationarity_method);
  ReadBool(j, "", "multipliers_unique", p.multipliers_unique);

  if (const auto stages = Field(j, "", "stages", false)) {
    size_t i = 0;
    for (Element e : ExpectArray(*stages, "stages")) {
      const std::string path = "stages[" + std::to_string(i++) + "]";
      ExpectObject(e, path);
      PlanStage s;
      ReadDouble(e, path, "parameter", false, s.parameter);
      ReadString(e, path, "status", false, s.status);
      ReadInt(e, path, "iterations", s.iterations);
      ReadDouble(e, path, "objective", false, s.objective);
      ReadDouble(e, path, "complementarity", false, s.complementarity);
      ReadDouble(e, path, "solve_time_s", false, s.solve_time_s);
      p.stages.push_back(std::move(s));
    }
  }

  if (const auto flights = Field(j, "", "flight_energy", false)) {
    size_t i = 0;
    for (Element e : ExpectArray(*flights, "flight_energy")) {
      const std::string path = "flight_energy[" + std::to_string(i++) + "]";
      ExpectObject(e, path);
      FlightEnergy f;
      ReadDouble(e, path, "t_start", true, f.t_start);
      ReadDouble(e, path, "t_end", true, f.t_end);
      ReadDouble(e, path, "error", true, f.error);
      p.flight_energy.push_back(f);
    }
  }

  const simdjson::dom::array traj = ExpectArray(*Field(j, "", "trajectory", true), "trajectory");
  p.trajectory.reserve(traj.size());
  size_t i = 0;
  for (Element e : traj) {
    const std::string path = "trajectory[" + std::to_string(i++) + "]";
    ExpectObject(e, path);
    Knot k;
    ReadDouble(e, path, "t", true, k.t);
    ReadVector(e, path, "q", true, k.q);
    ReadVector(e, path, "v", true, k.v);
    ReadVector(e, path, "u", false, k.u);
    ReadVector(e, path, "lambda_n", false, k.lambda_n);
    ReadVector(e, path, "lambda_t", false, k.lambda_t);
    ReadVector(e, path, "phi", false, k.phi);
    ReadPoints(e, path, "contact_point", k.contact_point);
    ReadPoints(e, path, "contact_normal", k.contact_normal);
    ReadPoints(e, path, "contact_impulse", k.contact_impulse);
    if (!p.trajectory.empty()) {
      const Knot& k0 = p.trajectory.front();
      if (k.q.size() != k0.q.size())
        Fail(path + ".q", "has " + std::to_string(k.q.size()) + " entries, trajectory[0].q has " +
                              std::to_string(k0.q.size()));
      if (k.v.size() != k0.v.size())
        Fail(path + ".v", "has " + std::to_string(k.v.size()) + " entries, trajectory[0].v has " +
                              std::to_string(k0.v.size()));
    }
    p.trajectory.push_back(std::move(k));
  }
  return p;
}

void WritePlanFile(const Plan& plan, const std::string& path) {
  const std::string text = PlanToJson(plan) + "\n";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write plan file '" + path + "': cannot open '" + tmp + "': " + ErrnoText());
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      const std::string err = ErrnoText();
      out.close();
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write plan file '" + path + "': write to '" + tmp + "' failed: " + err);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = ErrnoText();
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write plan file '" + path + "': rename from '" + tmp + "' failed: " + err);
  }
}

Plan ReadPlanFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read plan file '" + path + "': " + ErrnoText());
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read plan file '" + path + "': read failed: " + ErrnoText());
  try {
    return PlanFromJson(ss.str());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("cannot read plan file '" + path + "': " + e.what());
  }
}

}  // namespace footfall::cito
