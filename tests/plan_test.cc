/// @file plan_test.cc
/// @brief Tests of plan.json (plan.h): exact round trip, NaN as null, errors that name
/// the field or the file, atomic writing.

#include "footfall/cito/plan/plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <unistd.h>  // getpid

namespace footfall::cito {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Random doubles over many magnitudes, including the awkward ones for text round trips.
class RandomDoubles {
 public:
  explicit RandomDoubles(unsigned seed) : rng_(seed) {}
  double operator()() {
    std::uniform_real_distribution<double> mant(-1.0, 1.0);
    std::uniform_int_distribution<int> expo(-30, 30);
    return std::ldexp(mant(rng_), expo(rng_));
  }
  Eigen::VectorXd Vector(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = (*this)();
    return v;
  }

 private:
  std::mt19937_64 rng_;
};

Plan RandomPlan(unsigned seed, int knots = 7) {
  RandomDoubles r(seed);
  Plan p;
  p.model = "hopper \"v2\" <test> & \xc3\xa9";  // quotes, markup characters and UTF-8
  p.status = "solved";
  p.message = "line 1\nline 2\ttab";
  p.strategy = "relaxation";
  p.solver = "ipopt";
  p.cost = r();
  p.dt = 0.025;
  p.iterations = 123;
  p.solve_time_s = r();
  p.solver_complementarity = r();
  p.check.dynamics_residual = r();
  p.check.complementarity_violation = r();
  p.check.penetration = r();
  p.check.friction_violation = r();
  p.check.negative_normal_impulse = r();
  p.check.valid = true;
  p.stationarity = "M";
  p.biactive_pairs = 3;
  for (int s = 0; s < 3; ++s) {
    PlanStage st;
    st.parameter = r();
    st.status = "stage" + std::to_string(s);
    st.iterations = 10 + s;
    st.objective = r();
    st.complementarity = r();
    st.solve_time_s = r();
    p.stages.push_back(st);
  }
  for (int k = 0; k < knots; ++k) {
    Knot kn;
    kn.t = k * p.dt;
    kn.q = r.Vector(5);
    kn.v = r.Vector(5);
    kn.u = r.Vector(2);
    kn.lambda_n = r.Vector(2);
    kn.lambda_t = r.Vector(2);
    kn.phi = r.Vector(2);
    if (k + 1 < knots)
      for (int c = 0; c < 2; ++c) {
        kn.contact_point.push_back(r.Vector(2));
        kn.contact_normal.push_back(r.Vector(2));
        kn.contact_impulse.push_back(r.Vector(2));
      }
    p.trajectory.push_back(kn);
  }
  p.flight_energy = {{0.1, 0.4, r()}, {0.7, 0.9, r()}};
  p.trajectory.back().u.setZero();
  p.trajectory.back().lambda_n.setZero();
  Eigen::VectorXd& q = p.trajectory[knots > 1 ? 1 : 0].q;
  q[0] = -0.0;
  q[1] = std::numeric_limits<double>::min();
  q[2] = std::numeric_limits<double>::denorm_min();
  q[3] = std::numeric_limits<double>::max();
  q[4] = 0.1 + 0.2;
  return p;
}

/// Bitwise equality of doubles (distinguishes -0.0; NaN == NaN).
bool Same(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b && std::signbit(a) == std::signbit(b);
}

void ExpectSame(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    EXPECT_TRUE(Same(a[i], b[i])) << what << "[" << i << "]: " << a[i] << " vs " << b[i];
}

void ExpectSamePlan(const Plan& a, const Plan& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.strategy, b.strategy);
  EXPECT_EQ(a.solver, b.solver);
  EXPECT_TRUE(Same(a.cost, b.cost));
  EXPECT_TRUE(Same(a.dt, b.dt));
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_TRUE(Same(a.solve_time_s, b.solve_time_s));
  EXPECT_TRUE(Same(a.solver_complementarity, b.solver_complementarity));
  EXPECT_TRUE(Same(a.check.dynamics_residual, b.check.dynamics_residual));
  EXPECT_TRUE(Same(a.check.complementarity_violation, b.check.complementarity_violation));
  EXPECT_TRUE(Same(a.check.penetration, b.check.penetration));
  EXPECT_TRUE(Same(a.check.friction_violation, b.check.friction_violation));
  EXPECT_TRUE(Same(a.check.negative_normal_impulse, b.check.negative_normal_impulse));
  EXPECT_EQ(a.check.valid, b.check.valid);
  EXPECT_EQ(a.stationarity, b.stationarity);
  EXPECT_EQ(a.biactive_pairs, b.biactive_pairs);
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (size_t i = 0; i < a.stages.size(); ++i) {
    EXPECT_TRUE(Same(a.stages[i].parameter, b.stages[i].parameter));
    EXPECT_EQ(a.stages[i].status, b.stages[i].status);
    EXPECT_EQ(a.stages[i].iterations, b.stages[i].iterations);
    EXPECT_TRUE(Same(a.stages[i].objective, b.stages[i].objective));
    EXPECT_TRUE(Same(a.stages[i].complementarity, b.stages[i].complementarity));
    EXPECT_TRUE(Same(a.stages[i].solve_time_s, b.stages[i].solve_time_s));
  }
  EXPECT_EQ(a.flight_energy, b.flight_energy);
  EXPECT_EQ(a.integrator, b.integrator);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t k = 0; k < a.trajectory.size(); ++k) {
    const std::string at = "trajectory[" + std::to_string(k) + "].";
    EXPECT_TRUE(Same(a.trajectory[k].t, b.trajectory[k].t)) << at << "t";
    ExpectSame(a.trajectory[k].q, b.trajectory[k].q, at + "q");
    ExpectSame(a.trajectory[k].v, b.trajectory[k].v, at + "v");
    ExpectSame(a.trajectory[k].u, b.trajectory[k].u, at + "u");
    ExpectSame(a.trajectory[k].lambda_n, b.trajectory[k].lambda_n, at + "lambda_n");
    ExpectSame(a.trajectory[k].lambda_t, b.trajectory[k].lambda_t, at + "lambda_t");
    ExpectSame(a.trajectory[k].phi, b.trajectory[k].phi, at + "phi");
    for (auto field : {&Knot::contact_point, &Knot::contact_normal, &Knot::contact_impulse}) {
      const auto &va = a.trajectory[k].*field, &vb = b.trajectory[k].*field;
      ASSERT_EQ(va.size(), vb.size()) << at << "contact fields";
      for (size_t c = 0; c < va.size(); ++c) ExpectSame(va[c], vb[c], at + "contact field");
    }
  }
}

/// Message of the std::runtime_error that `f` throws ("" and a test failure if none).
template <class F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error thrown";
  return "";
}

/// A minimal valid plan as JSON text, with `knots` replacing the trajectory array.
std::string MinimalJson(const std::string& knots) {
  return R"({"status": "solved", "dt": 0.1, "trajectory": )" + knots + "}";
}

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("footfall_plan_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(PlanJson, RoundTripIsExact) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Plan p = RandomPlan(seed);
    ExpectSamePlan(p, PlanFromJson(PlanToJson(p)));
    ExpectSamePlan(p, PlanFromJson(PlanToJson(p, -1)));  // compact form
    ExpectSamePlan(p, PlanFromJson(PlanToJson(p, 4)));
  }
}

TEST(PlanJson, WritesEveryDocumentedFieldAtTopLevel) {
  const std::string text = PlanToJson(RandomPlan(4), -1);
  for (const char* key :
       {"model", "status", "message", "strategy", "solver", "cost", "dt", "iterations", "solve_time_s",
        "solver_complementarity", "complementarity_violation", "dynamics_residual", "penetration",
        "friction_violation", "negative_normal_impulse", "valid", "stationarity", "biactive_pairs", "stages",
        "trajectory", "parameter", "objective", "complementarity", "lambda_n", "lambda_t", "phi", "contact_point",
        "contact_normal", "contact_impulse", "integrator", "flight_energy", "swept_penetration", "kinematic_violation",
        "stance_slip"})
    EXPECT_NE(text.find(std::string("\"") + key + "\":"), std::string::npos) << key;
  // The check is flattened, not nested.
  EXPECT_EQ(text.find("\"check\""), std::string::npos);
  // A person reads the header first: status precedes the trajectory.
  EXPECT_LT(text.find("\"status\""), text.find("\"trajectory\""));
}

TEST(PlanJson, NonFiniteIsNullAndReadsBackAsNaN) {
  Plan p = RandomPlan(5, 3);
  p.cost = kNaN;
  p.check.dynamics_residual = kInf;
  p.trajectory[0].q[2] = kNaN;
  p.trajectory[2].phi[1] = -kInf;
  p.stages[0].objective = kNaN;
  const std::string text = PlanToJson(p, -1);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  EXPECT_NE(text.find("\"cost\":null"), std::string::npos) << text.substr(0, 400);

  const Plan back = PlanFromJson(text);
  EXPECT_TRUE(std::isnan(back.cost));
  EXPECT_TRUE(std::isnan(back.check.dynamics_residual));
  EXPECT_TRUE(std::isnan(back.trajectory[0].q[2]));
  EXPECT_TRUE(std::isnan(back.trajectory[2].phi[1]));
  EXPECT_TRUE(std::isnan(back.stages[0].objective));
  EXPECT_TRUE(Same(back.trajectory[0].q[1], p.trajectory[0].q[1]));
}

TEST(PlanJson, OptionalFieldsTakeDefaults) {
  const Plan p = PlanFromJson(MinimalJson(R"([{"t": 0, "q": [1, 2], "v": [3, 4]}])"));
  const Plan d;
  EXPECT_EQ(p.status, "solved");
  EXPECT_EQ(p.dt, 0.1);
  EXPECT_EQ(p.model, d.model);
  EXPECT_EQ(p.iterations, d.iterations);
  EXPECT_EQ(p.biactive_pairs, -1);
  EXPECT_FALSE(p.check.valid);
  EXPECT_TRUE(p.stages.empty());
  ASSERT_EQ(p.trajectory.size(), 1u);
  EXPECT_EQ(p.trajectory[0].q, Eigen::Vector2d(1, 2));
  EXPECT_EQ(p.trajectory[0].u.size(), 0);
  EXPECT_EQ(p.trajectory[0].phi.size(), 0);
}

TEST(PlanJson, MissingTrajectoryNamesTheField) {
  const std::string msg = ErrorOf([] { PlanFromJson(R"({"status": "solved", "dt": 0.1})"); });
  EXPECT_NE(msg.find("trajectory"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
}

TEST(PlanJson, MissingStatusAndDtNameTheField) {
  std::string msg = ErrorOf([] { PlanFromJson(R"({"dt": 0.1, "trajectory": []})"); });
  EXPECT_NE(msg.find("status"), std::string::npos) << msg;
  msg = ErrorOf([] { PlanFromJson(R"({"status": "solved", "trajectory": []})"); });
  EXPECT_NE(msg.find("dt"), std::string::npos) << msg;
  msg = ErrorOf([] { PlanFromJson(MinimalJson(R"([{"t": 0, "q": [1]}])")); });
  EXPECT_NE(msg.find("trajectory[0].v"), std::string::npos) << msg;
}

TEST(PlanJson, QNotAnArrayNamesTheKnot) {
  const std::string knots = R"([{"t": 0, "q": [1], "v": [0]}, {"t": 0.1, "q": [1], "v": [0]},
                                {"t": 0.2, "q": [1], "v": [0]}, {"t": 0.3, "q": "oops", "v": [0]}])";
  const std::string msg = ErrorOf([&] { PlanFromJson(MinimalJson(knots)); });
  EXPECT_NE(msg.find("plan: trajectory[3].q: expected an array of numbers"), std::string::npos) << msg;
}

TEST(PlanJson, NonNumberElementNamesTheKnot) {
  const std::string msg = ErrorOf([] { PlanFromJson(MinimalJson(R"([{"t": 0, "q": [1, "x"], "v": [0, 0]}])")); });
  EXPECT_NE(msg.find("trajectory[0].q"), std::string::npos) << msg;
}

TEST(PlanJson, WrongScalarTypeNamesTheField) {
  std::string msg = ErrorOf([] { PlanFromJson(R"({"status": "solved", "dt": "fast", "trajectory": []})"); });
  EXPECT_NE(msg.find("dt"), std::string::npos) << msg;
  msg = ErrorOf([] { PlanFromJson(R"({"status": 3, "dt": 0.1, "trajectory": []})"); });
  EXPECT_NE(msg.find("status"), std::string::npos) << msg;
  msg = ErrorOf(
      [] { PlanFromJson(R"({"status": "solved", "dt": 0.1, "trajectory": [], "stages": [{"iterations": 1.5}]})"); });
  EXPECT_NE(msg.find("stages[0].iterations"), std::string::npos) << msg;
  msg = ErrorOf([] { PlanFromJson(R"({"status": "solved", "dt": 0.1, "trajectory": {}})"); });
  EXPECT_NE(msg.find("trajectory"), std::string::npos) << msg;
}

TEST(PlanJson, ContactPairOfWrongLengthNamesTheEntry) {
  EXPECT_NE(ErrorOf([] {
              PlanFromJson(MinimalJson(R"([{"t": 0, "q": [0], "v": [0], "contact_point": [[1, 2], [3]]}])"));
            }).find("plan: trajectory[0].contact_point[1]: expected [x, z] or [x, y, z], got 1 numbers"),
            std::string::npos);
  // Planar (x, z) and spatial (x, y, z) points do not mix in one knot.
  EXPECT_NE(ErrorOf([] {
              PlanFromJson(MinimalJson(R"([{"t": 0, "q": [0], "v": [0], "contact_point": [[1, 2, 3], [3, 4]]}])"));
            }).find("plan: trajectory[0].contact_point[1]: has 2 numbers, entry 0 has 3"),
            std::string::npos);
}

TEST(PlanJson, SpatialContactVectorsRoundTrip) {
  const Plan p = PlanFromJson(MinimalJson(
      R"([{"t": 0, "q": [0], "v": [0], "contact_point": [[1, 2, 3]], "contact_impulse": [[0.5, -0.25, 9]]}])"));
  ASSERT_EQ(p.trajectory[0].contact_point.size(), 1u);
  EXPECT_EQ(p.trajectory[0].contact_point[0], Eigen::Vector3d(1, 2, 3));
  const Plan back = PlanFromJson(PlanToJson(p));
  EXPECT_EQ(back.trajectory[0].contact_impulse[0], Eigen::Vector3d(0.5, -0.25, 9));
}

TEST(PlanJson, InconsistentKnotSizesNameTheKnot) {
  std::string msg = ErrorOf([] {
    PlanFromJson(MinimalJson(R"([{"t": 0, "q": [1, 2], "v": [0, 0]}, {"t": 0.1, "q": [1, 2], "v": [0, 0]},
                                 {"t": 0.2, "q": [1, 2, 3], "v": [0, 0]}])"));
  });
  EXPECT_NE(msg.find("trajectory[2].q"), std::string::npos) << msg;
  msg = ErrorOf([] {
    PlanFromJson(MinimalJson(R"([{"t": 0, "q": [1, 2], "v": [0, 0]}, {"t": 0.1, "q": [1, 2], "v": [0]}])"));
  });
  EXPECT_NE(msg.find("trajectory[1].v"), std::string::npos) << msg;
}

TEST(PlanJson, NotJsonIsReported) {
  std::string msg = ErrorOf([] { PlanFromJson("this is not json {"); });
  EXPECT_NE(msg.find("plan: not valid JSON"), std::string::npos) << msg;
  msg = ErrorOf([] { PlanFromJson(""); });
  EXPECT_NE(msg.find("not valid JSON"), std::string::npos) << msg;
  msg = ErrorOf([] { PlanFromJson("[1, 2, 3]"); });
  EXPECT_NE(msg.find("object"), std::string::npos) << msg;
}

TEST(PlanFile, WriteThenReadLeavesNoTemporary) {
  const auto path = TempPath("roundtrip.json");
  const Plan p = RandomPlan(6);
  WritePlanFile(p, path.string());
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  ExpectSamePlan(p, ReadPlanFile(path.string()));
  // Overwriting an existing file works and still leaves no temporary.
  const Plan p2 = RandomPlan(7, 2);
  WritePlanFile(p2, path.string());
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  ExpectSamePlan(p2, ReadPlanFile(path.string()));
  std::filesystem::remove(path);
}

TEST(PlanFile, MissingFileNamesTheFile) {
  const auto path = TempPath("does_not_exist.json");
  const std::string msg = ErrorOf([&] { ReadPlanFile(path.string()); });
  EXPECT_NE(msg.find("cannot read plan file '" + path.string() + "'"), std::string::npos) << msg;
}

TEST(PlanFile, BadContentNamesTheFileAndTheField) {
  const auto path = TempPath("bad.json");
  {
    std::ofstream out(path);
    out << R"({"status": "solved", "dt": 0.1})";
  }
  const std::string msg = ErrorOf([&] { ReadPlanFile(path.string()); });
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("trajectory"), std::string::npos) << msg;
  std::filesystem::remove(path);
}

TEST(PlanFile, UnwritableDirectoryNamesTheFile) {
  const std::string path = (TempPath("no_such_dir") / "plan.json").string();
  const std::string msg = ErrorOf([&] { WritePlanFile(RandomPlan(8, 1), path); });
  EXPECT_NE(msg.find("'" + path + "'"), std::string::npos) << msg;
}

}  // namespace
}  // namespace footfall::cito
