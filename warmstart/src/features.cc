#include "footfall/warmstart/features.h"

#include <cmath>
#include <vector>

namespace footfall::warmstart {

namespace {

// Scales of docs/warmstart.md: one feature unit is this much physical change.
constexpr double kPositionUnit = 0.1;   // m or rad
constexpr double kVelocityUnit = 0.5;   // m/s or rad/s
constexpr double kHorizonUnit = 0.1;    // s
constexpr double kFrictionUnit = 0.1;
constexpr int kProfileSamples = 9;
constexpr double kProfileStart = -0.25, kProfileStep = 0.25;  // m, relative to x_0
// Each profile sample weighs 1/sqrt(n): a uniform 0.1 m rise of the profile is one unit.
const double kProfileUnit = kPositionUnit * std::sqrt(static_cast<double>(kProfileSamples));

double OrZero(double v) { return std::isfinite(v) ? v : 0.0; }

std::string Mask(const Eigen::VectorXd& v) {
  std::string m;
  for (int i = 0; i < v.size(); ++i) m += std::isfinite(v[i]) ? '1' : '0';
  return m;
}

}  // namespace

double Horizon(const cito::ProblemDefinition& problem) { return problem.spec.steps * problem.spec.dt; }

std::string ProblemSignature(const cito::ProblemDefinition& problem) {
  const cito::CitoSpec& s = problem.spec;
  std::string contact_x;
  for (const auto& [lo, hi] : s.final_contact_x) contact_x += (std::isfinite(lo) || std::isfinite(hi)) ? '1' : '0';
  return problem.model_name() + "|" + (s.friction == cito::FrictionModel::kCone ? "cone" : "pyramid") +
         "|q0:" + Mask(s.q_initial) + "|v0:" + Mask(s.v_initial) + "|qN:" + Mask(s.q_final) +
         "|vN:" + Mask(s.v_final) + "|x:" + contact_x;
}

Eigen::VectorXd ProblemFeatures(const cito::ProblemDefinition& problem) {
  if (problem.quadruped) throw cito::ProblemError("model", "quadruped: the library's features are the planar models'");
  const cito::CitoSpec& s = problem.spec;
  const int nq = static_cast<int>(s.q_initial.size());
  const double x0 = OrZero(s.q_initial[0]);
  std::vector<double> f;
  for (int i = 1; i < nq; ++i) f.push_back(OrZero(s.q_initial[i]) / kPositionUnit);
  for (int i = 0; i < nq; ++i) f.push_back(OrZero(s.v_initial[i]) / kVelocityUnit);
  // Goal relative to the start along x; absolute elsewhere.
  f.push_back((std::isfinite(s.q_final[0]) ? s.q_final[0] - x0 : 0.0) / kPositionUnit);
  for (int i = 1; i < nq; ++i) f.push_back(OrZero(s.q_final[i]) / kPositionUnit);
  for (int i = 0; i < nq; ++i) f.push_back(OrZero(s.v_final[i]) / kVelocityUnit);
  for (const auto& [lo, hi] : s.final_contact_x) {
    f.push_back((std::isfinite(lo) ? lo - x0 : 0.0) / kPositionUnit);
    f.push_back((std::isfinite(hi) ? hi - x0 : 0.0) / kPositionUnit);
  }
  for (int j = 0; j < kProfileSamples; ++j) {
    f.push_back(s.terrain.Height(x0 + kProfileStart + j * kProfileStep) / kProfileUnit);
  }
  f.push_back(Horizon(problem) / kHorizonUnit);
  f.push_back(s.mu / kFrictionUnit);
  return Eigen::Map<const Eigen::VectorXd>(f.data(), static_cast<Eigen::Index>(f.size()));
}

}  // namespace footfall::warmstart
