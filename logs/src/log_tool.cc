#include "footfall/logs/log_tool.h"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "footfall/cito/models/so3.h"
#include "footfall/cito/plan/quadruped_plan.h"
#include "footfall/cito/pictures/quadruped_svg.h"
#include "footfall/cito/pictures/svg.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/logs/log_view.h"

namespace footfall::logs {

namespace {

std::string Seconds(uint64_t ns) { return fmt::format("{:.3f}", static_cast<double>(ns) * 1e-9); }

std::string Bytes(uint64_t n) {
  if (n >= 10u << 20) return fmt::format("{:.1f} MiB", n / 1048576.0);
  if (n >= 10u << 10) return fmt::format("{:.1f} KiB", n / 1024.0);
  return fmt::format("{} B", n);
}

/// The request a message is about: its request_id member (every Footfall type that has one).
std::string RequestOf(const nlohmann::ordered_json& m) {
  if (m.is_object()) {
    auto it = m.find("request_id");
    if (it != m.end() && it->is_string()) return it->get<std::string>();
  }
  return "";
}

void CutStrings(nlohmann::ordered_json& j, size_t max) {
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s.size() > max) j = s.substr(0, max) + fmt::format("...({} bytes)", s.size());
  } else if (j.is_structured()) {
    for (auto& e : j) CutStrings(e, max);
  }
}

}  // namespace

std::string InfoText(const McapReader& log) {
  const McapSummary& s = log.summary();
  std::ostringstream o;
  o << "file:        " << log.name() << " (" << Bytes(s.file_size) << ")\n";
  o << "library:     " << (s.header_library.empty() ? "(none)" : s.header_library) << "\n";
  std::string compression;
  for (const auto& [c, n] : s.compression_chunks) compression += fmt::format("{}{} x {}", compression.empty() ? "" : ", ", n, c.empty() ? "none" : c);
  o << "chunks:      " << s.chunk_count << (compression.empty() ? "" : " (" + compression + ")");
  if (s.uncompressed_bytes > 0)
    o << fmt::format(", {} of records in {} ({:.1f}%)", Bytes(s.uncompressed_bytes), Bytes(s.compressed_bytes),
                     100.0 * s.compressed_bytes / s.uncompressed_bytes);
  o << "\n";
  o << "closed:      " << (s.has_footer && s.has_data_end ? "yes (summary and indexes present)" : "no: " + s.stopped) << "\n";
  uint64_t first = UINT64_MAX, last = 0;
  std::map<uint16_t, std::pair<uint64_t, uint64_t>> per_channel;  // count, bytes
  for (const auto& m : log.messages()) {
    first = std::min(first, m.log_time);
    last = std::max(last, m.log_time);
    auto& c = per_channel[m.channel_id];
    ++c.first;
    c.second += m.data.size();
  }
  o << "messages:    " << log.messages().size() << "\n";
  if (!log.messages().empty())
    o << "time:        " << Seconds(first) << " .. " << Seconds(last) << " (" << fmt::format("{:.3f}", (last - first) * 1e-9)
      << " s, log time, s since the Unix epoch)\n";
  o << "channels:    " << log.channels().size() << "\n";
  for (const auto& [id, c] : log.channels()) {
    const Schema* schema = log.SchemaOf(c);
    const auto counts = per_channel[id];
    o << fmt::format("  {:>3} {:<26} {:>7} msgs {:>10}  {} / {}\n", id, c.topic, counts.first, Bytes(counts.second),
                     schema ? schema->name + " (" + schema->encoding + ")" : "(no schema)", c.message_encoding);
    std::string qos;
    for (const auto& [k, v] : c.metadata)
      if (k.rfind("qos.", 0) == 0) qos += fmt::format("{}{}={}", qos.empty() ? "" : " ", k.substr(4), v);
    if (!qos.empty()) o << "      " << qos << "\n";
  }
  return o.str();
}

size_t Cat(const McapReader& log, const CatOptions& options, std::ostream& out) {
  options.filter.Check();
  LogView view(log);
  uint64_t first = UINT64_MAX;
  for (const auto& m : log.messages()) first = std::min(first, m.log_time);
  const uint64_t begin = first + static_cast<uint64_t>(std::max(0.0, options.start_s) * 1e9);
  const uint64_t end = options.duration_s < 0 ? UINT64_MAX : begin + static_cast<uint64_t>(options.duration_s * 1e9);
  size_t n = 0;
  for (const auto& m : log.messages()) {
    const Channel& c = log.channels().at(m.channel_id);
    if (m.log_time < begin || m.log_time > end || !options.filter.Keeps(c.topic)) continue;
    nlohmann::ordered_json message = view.Decode(m);
    if (!options.request_id.empty() && RequestOf(message) != options.request_id) continue;
    if (options.max_string > 0) CutStrings(message, options.max_string);
    nlohmann::ordered_json line;
    line["topic"] = c.topic;
    line["log_time"] = m.log_time;
    line["publish_time"] = m.publish_time;
    line["sequence"] = m.sequence;
    line["message"] = std::move(message);
    out << line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    ++n;
  }
  return n;
}

LoggedPlan FindPlan(const McapReader& log, const std::string& request_id, const std::string& job_id) {
  LogView view(log);
  LoggedPlan found;
  std::string text, request = request_id;
  if (!job_id.empty()) {
    view.ForEach("footfall/job_result", [&](const Message&, const nlohmann::ordered_json& r) {
      if (r["job_id"] == job_id && !r["plan_json"].get<std::string>().empty()) {
        text = r["plan_json"].get<std::string>();
        request = r["request_id"].get<std::string>();
        found.source = "job_result of job " + job_id;
      }
    });
  } else {
    unsigned best = 0;
    view.ForEach("footfall/best_plan", [&](const Message&, const nlohmann::ordered_json& b) {
      if (b["request_id"] == request_id && b["revision"].get<unsigned>() >= best) {
        best = b["revision"].get<unsigned>();
        text = b["plan_json"].get<std::string>();
        found.source = fmt::format("best_plan revision {} of request {}", best, request_id);
      }
    });
  }
  if (text.empty())
    throw std::runtime_error(log.name() + ": no plan of " + (job_id.empty() ? "request '" + request_id + "'" : "job '" + job_id + "'") +
                             " in the log (" + (job_id.empty() ? "footfall/best_plan" : "footfall/job_result") + ")");
  found.plan = cito::PlanFromJson(text);
  for (const char* topic : {"footfall/plan_request", "footfall/job"})
    if (found.problem_yaml.empty())
      view.ForEach(topic, [&](const Message&, const nlohmann::ordered_json& m) {
        if (m["request_id"] == request && found.problem_yaml.empty()) found.problem_yaml = m["problem_yaml"].get<std::string>();
      });
  return found;
}

std::string PlanCsv(const LoggedPlan& logged) {
  const cito::Plan& plan = logged.plan;
  std::vector<std::string> qn, un;
  if (!logged.problem_yaml.empty()) {
    const auto def = cito::ParseProblem(logged.problem_yaml, "problem_yaml");
    qn = def.quadruped ? cito::QuadrupedCoordinateNames() : def.model->coordinate_names();
    if (def.model) un = def.model->input_names();
  }
  const size_t nq = plan.trajectory.empty() ? 0 : plan.trajectory[0].q.size();
  const size_t nu = plan.trajectory.empty() ? 0 : plan.trajectory[0].u.size();
  const size_t nc = plan.trajectory.empty() ? 0 : plan.trajectory[0].lambda_n.size();
  // The model's names when they fit the plan, else q0, q1, ... (fmt: GCC 12 warns falsely on "q" + to_string).
  auto fit = [](std::vector<std::string>& names, size_t n, const char* prefix) {
    if (names.size() == n) return;
    names.clear();
    for (size_t i = 0; i < n; ++i) names.push_back(fmt::format("{}{}", prefix, i));
  };
  fit(qn, nq, "q");
  fit(un, nu, "u");
  std::ostringstream o;
  o << "t";
  for (const auto& n : qn) o << ",q_" << n;
  for (const auto& n : qn) o << ",v_" << n;
  for (const auto& n : un) o << ",u_" << n;
  for (size_t c = 0; c < nc; ++c) o << ",lambda_n_" << c << ",phi_" << c;
  o << "\n";
  auto cell = [&](const Eigen::VectorXd& v, size_t i) { return i < static_cast<size_t>(v.size()) ? fmt::format(",{:.17g}", v[i]) : std::string(","); };
  for (const auto& k : plan.trajectory) {
    o << fmt::format("{:.17g}", k.t);
    for (size_t i = 0; i < nq; ++i) o << cell(k.q, i);
    for (size_t i = 0; i < nq; ++i) o << cell(k.v, i);
    for (size_t i = 0; i < nu; ++i) o << cell(k.u, i);
    for (size_t c = 0; c < nc; ++c) o << cell(k.lambda_n, c) << cell(k.phi, c);
    o << "\n";
  }
  return o.str();
}

namespace {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out || !(out << text) || !(out.flush())) throw std::runtime_error(path + ": cannot write");
}

cito::ProblemDefinition ProblemOf(const LoggedPlan& plan, const std::string& what) {
  if (plan.problem_yaml.empty())
    throw std::runtime_error(what + " needs the plan's problem, and the log has no plan_request or job sample of its request");
  return cito::ParseProblem(plan.problem_yaml, "problem_yaml");
}

}  // namespace

void ExportPlan(const LoggedPlan& plan, const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json") {
    cito::WritePlanFile(plan.plan, path);
  } else if (ext == ".csv") {
    WriteText(path, PlanCsv(plan));
  } else if (ext == ".svg") {
    const auto def = ProblemOf(plan, "an SVG picture");
    cito::SvgOptions svg;
    svg.mu = def.spec.mu;
    if (def.quadruped)
      cito::WriteQuadrupedMotionSvg(plan.plan, *def.quadruped, svg, path);
    else
      cito::WriteMotionSvg(plan.plan, *def.model, def.spec.terrain, svg, path);
  } else {
    throw std::runtime_error(path + ": unknown format '" + ext + "' (.json, .csv or .svg)");
  }
}

namespace {

using Json = nlohmann::ordered_json;

Json Vec3(double x, double y, double z) { return Json{{"x", x}, {"y", y}, {"z", z}}; }
Json Color(double r, double g, double b, double a) { return Json{{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }
/// A pose at (x, 0, z) whose x axis points along (dx, dz) in the x-z plane: a rotation about y.
Json Pose(double x, double z, double dx = 1, double dz = 0) {
  const double alpha = -std::atan2(dz, dx);
  return Json{{"position", Vec3(x, 0, z)},
              {"orientation", Json{{"x", 0.0}, {"y", std::sin(alpha / 2)}, {"z", 0.0}, {"w", std::cos(alpha / 2)}}}};
}
Json Time(uint64_t ns) { return Json{{"sec", ns / 1000000000u}, {"nsec", ns % 1000000000u}}; }

/// The JSON Schema of the subset of foxglove.SceneUpdate written here (Foxglove identifies the
/// message type by the schema name; the schema says what the messages hold).
const char* kSceneUpdateSchema = R"({"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":{"type":"object"},"frame_locked":{"type":"boolean"},"metadata":{"type":"array"},"arrows":{"type":"array"},"cubes":{"type":"array"},"spheres":{"type":"array"},"cylinders":{"type":"array"},"lines":{"type":"array"},"triangles":{"type":"array"},"texts":{"type":"array"},"models":{"type":"array"}}}}}})";

Json Entity(const std::string& id, uint64_t ns) {
  return Json{{"timestamp", Time(ns)}, {"frame_id", "world"}, {"id", id}, {"lifetime", Time(0)}, {"frame_locked", false},
              {"metadata", Json::array()}, {"arrows", Json::array()}, {"cubes", Json::array()}, {"spheres", Json::array()},
              {"cylinders", Json::array()}, {"lines", Json::array()}, {"triangles", Json::array()}, {"texts", Json::array()},
              {"models", Json::array()}};
}

}  // namespace

namespace {

/// A pose at p with the rotation of the rotation vector theta (so3::Exp), as a unit quaternion.
Json Pose3(const Eigen::Vector3d& p, const Eigen::Vector3d& theta) {
  const Eigen::Quaterniond q(cito::so3::Exp<double>(theta));
  return Json{{"position", Vec3(p.x(), p.y(), p.z())},
              {"orientation", Json{{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

/// A pose at p whose x axis points along d (an arrow's direction).
Json PoseAlong(const Eigen::Vector3d& p, const Eigen::Vector3d& d) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), d);
  return Json{{"position", Vec3(p.x(), p.y(), p.z())},
              {"orientation", Json{{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

/// The quadruped's scene (docs/logs.md): the 3-D terrain boxes (and the ground), the base as a box
/// with its orientation, each foot as a sphere with its leg, and where an impulse acts, its force.
void ExportQuadrupedScene(const LoggedPlan& logged, const cito::QuadrupedSpec& spec, McapWriter& out, uint16_t channel,
                          uint64_t start_ns) {
  std::vector<cito::QuadrupedKnot> knots;
  try {
    knots = cito::QuadrupedKnotsOf(logged.plan);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(logged.source + ": not a quadruped plan: " + e.what());
  }
  double f_max = 0.0;
  for (const auto& k : knots)
    for (const auto& F : k.impulse) f_max = std::max(f_max, F.norm());
  const Eigen::Vector3d body = 2.0 * spec.robot.nominal_feet[0].cwiseAbs().cwiseMax(Eigen::Vector3d(0.1, 0.1, 0.0));
  for (size_t k = 0; k < knots.size(); ++k) {
    const cito::QuadrupedKnot& a = knots[k];
    const uint64_t ns = start_ns + static_cast<uint64_t>(std::max(0.0, a.t) * 1e9);
    Json terrain = Entity("terrain", ns);
    if (spec.terrain.has_ground())
      terrain["cubes"].push_back(Json{{"pose", Pose3(Eigen::Vector3d(0, 0, -0.005), Eigen::Vector3d::Zero())},
                                      {"size", Vec3(40, 40, 0.01)}, {"color", Color(0.5, 0.5, 0.5, 1)}});
    for (const auto& b : spec.terrain.boxes()) {
      // Stepping stones (no ground) stand on nothing: drawn 0.2 m deep below their tops.
      const double bottom = spec.terrain.has_ground() ? 0.0 : b.height - 0.2;
      terrain["cubes"].push_back(
          Json{{"pose", Pose3(Eigen::Vector3d((b.x_min + b.x_max) / 2, (b.y_min + b.y_max) / 2, (b.height + bottom) / 2),
                              Eigen::Vector3d::Zero())},
               {"size", Vec3(b.x_max - b.x_min, b.y_max - b.y_min, b.height - bottom)},
               {"color", Color(0.6, 0.45, 0.3, 1)}});
    }
    Json robot = Entity("robot", ns);
    robot["cubes"].push_back(Json{{"pose", Pose3(a.r, a.theta)}, {"size", Vec3(body.x(), body.y(), 0.15)},
                                  {"color", Color(0.1, 0.3, 0.9, 0.8)}});
    Json legs = Json::array();
    for (const auto& p : a.feet) {
      robot["spheres"].push_back(Json{{"pose", Pose3(p, Eigen::Vector3d::Zero())}, {"size", Vec3(0.04, 0.04, 0.04)},
                                      {"color", Color(0.1, 0.1, 0.1, 1)}});
      legs.push_back(Vec3(a.r.x(), a.r.y(), a.r.z()));
      legs.push_back(Vec3(p.x(), p.y(), p.z()));
    }
    robot["lines"].push_back(Json{{"type", 2 /* LINE_LIST */}, {"pose", Pose(0, 0)}, {"thickness", 0.02},
                                  {"scale_invariant", false}, {"points", legs}, {"color", Color(0.1, 0.3, 0.9, 1)},
                                  {"colors", Json::array()}, {"indices", Json::array()}});
    Json contacts = Entity("contacts", ns);
    // Step k's impulse acts at the feet of knot k + 1 (plan.json's contact_point): shown there.
    if (k > 0)
      for (int i = 0; i < cito::SingleRigidBodyQuadruped::kFeet; ++i) {
        const Eigen::Vector3d& F = knots[k - 1].impulse[i];
        const double length = 0.5 * F.norm() / std::max(f_max, 1e-12);
        if (!(F.norm() > 1e-6 * std::max(f_max, 1e-12)) || length < 1e-3) continue;
        contacts["arrows"].push_back(Json{{"pose", PoseAlong(a.feet[i], F)}, {"shaft_length", length},
                                          {"shaft_diameter", 0.015}, {"head_length", 0.05}, {"head_diameter", 0.04},
                                          {"color", Color(0.9, 0.4, 0.1, 1)}});
      }
    const Json update{{"deletions", Json::array()}, {"entities", Json::array({terrain, robot, contacts})}};
    out.Write(channel, ns, ns, update.dump());
  }
}

}  // namespace

void ExportScene(const LoggedPlan& logged, const std::string& path, uint64_t start_ns) {
  const auto def = ProblemOf(logged, "a scene");
  const cito::Plan& plan = logged.plan;
  McapWriter out(path, {});
  const uint16_t schema = out.AddSchema("foxglove.SceneUpdate", "jsonschema", kSceneUpdateSchema);
  const uint16_t channel = out.AddChannel(schema, "/footfall/scene", "json", {{"plan", logged.source}});
  if (def.quadruped) {
    ExportQuadrupedScene(logged, *def.quadruped, out, channel, start_ns);
    out.Close();
    return;
  }
  const auto& model = *def.model;
  double lambda_max = 0;
  for (const auto& k : plan.trajectory)
    if (k.lambda_n.size() > 0) lambda_max = std::max(lambda_max, k.lambda_n.maxCoeff());
  for (size_t k = 0; k < plan.trajectory.size(); ++k) {
    const cito::Knot& knot = plan.trajectory[k];
    if (knot.q.size() != model.nq() || !std::isfinite(knot.t)) continue;
    const uint64_t ns = start_ns + static_cast<uint64_t>(std::max(0.0, knot.t) * 1e9);
    Json terrain = Entity("terrain", ns);
    if (def.spec.terrain.has_ground())
      terrain["cubes"].push_back(Json{{"pose", Pose(0, -0.005)}, {"size", Vec3(40, 2, 0.01)}, {"color", Color(0.5, 0.5, 0.5, 1)}});
    for (const auto& b : def.spec.terrain.boxes())
      terrain["cubes"].push_back(Json{{"pose", Pose((b.x_min + b.x_max) / 2, b.height / 2)},
                                      {"size", Vec3(b.x_max - b.x_min, 1, b.height)},
                                      {"color", Color(0.6, 0.45, 0.3, 1)}});
    Json robot = Entity("robot", ns);
    Json points = Json::array();
    for (const auto& s : model.Draw(knot.q.data())) {
      points.push_back(Vec3(s.from.x(), 0, s.from.y()));
      points.push_back(Vec3(s.to.x(), 0, s.to.y()));
    }
    robot["lines"].push_back(Json{{"type", 2 /* LINE_LIST */}, {"pose", Pose(0, 0)}, {"thickness", 0.03},
                                  {"scale_invariant", false}, {"points", points}, {"color", Color(0.1, 0.3, 0.9, 1)},
                                  {"colors", Json::array()}, {"indices", Json::array()}});
    Json contacts = Entity("contacts", ns);
    // Step k's impulse acts at q_{k+1} (plan.json's contact_point): shown at knot k + 1.
    if (k > 0) {
      const cito::Knot& prev = plan.trajectory[k - 1];
      for (size_t c = 0; c < prev.contact_point.size() && c < static_cast<size_t>(prev.lambda_n.size()); ++c) {
        if (!(prev.lambda_n[c] > 1e-6 * std::max(lambda_max, 1e-12))) continue;
        const Eigen::Vector2d p = prev.contact_point[c].head<2>();
        contacts["spheres"].push_back(Json{{"pose", Pose(p.x(), p.y())}, {"size", Vec3(0.06, 0.06, 0.06)}, {"color", Color(0.9, 0.1, 0.1, 1)}});
        if (c < prev.contact_impulse.size()) {
          const Eigen::Vector2d f = prev.contact_impulse[c].head<2>();
          const double length = 0.5 * f.norm() / std::max(lambda_max, 1e-12);
          if (length > 1e-3)
            contacts["arrows"].push_back(Json{{"pose", Pose(p.x(), p.y(), f.x(), f.y())}, {"shaft_length", length}, {"shaft_diameter", 0.015},
                                              {"head_length", 0.05}, {"head_diameter", 0.04}, {"color", Color(0.9, 0.4, 0.1, 1)}});
        }
      }
    }
    const Json update{{"deletions", Json::array()}, {"entities", Json::array({terrain, robot, contacts})}};
    out.Write(channel, ns, ns, update.dump());
  }
  out.Close();
}

}  // namespace footfall::logs
