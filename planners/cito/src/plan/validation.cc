#include "footfall/cito/plan/validation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace footfall::cito {

PlanCheck CheckPlan(const Plan& plan, const ContactModel& model, const CitoSpec& spec,
                    const PlanTolerances& tol) {
  const int nq = model.nq(), nu = model.nu(), nc = model.num_contacts();
  const int N = static_cast<int>(plan.trajectory.size()) - 1;
  if (N < 1) throw std::invalid_argument("plan has fewer than two knots");
  if (N != spec.steps) throw std::invalid_argument("plan has " + std::to_string(N) + " steps, problem " +
                                                   std::to_string(spec.steps));
  for (int k = 0; k <= N; ++k) {
    const Knot& kn = plan.trajectory[k];
    if (kn.q.size() != nq || kn.v.size() != nq || (k < N && (kn.u.size() != nu || kn.lambda_n.size() != nc ||
                                                             kn.lambda_t.size() != nc)))
      throw std::invalid_argument("plan knot " + std::to_string(k) + " has sizes that do not match model " +
                                  model.name());
  }
  const double h = spec.dt;
  const Eigen::MatrixXd B = model.InputMatrix();
  PlanCheck out;
  auto worse = [](double& slot, double value) { slot = std::isfinite(value) ? std::max(slot, value) : INFINITY; };

  auto contact_frame = [&](const Eigen::VectorXd& q, int c, Eigen::Vector2d& n, Eigen::Vector2d& t,
                           Eigen::Matrix<double, 2, Eigen::Dynamic>& J, double& phi) {
    double p[2];
    model.ContactPoint(q.data(), c, p);
    model.ContactJacobian(q.data(), c, J);
    double h_terrain, slope;
    spec.terrain.HeightAndSlope(p[0], h_terrain, slope);
    n = Eigen::Vector2d(-slope, 1.0).normalized();
    t = Eigen::Vector2d(n.y(), -n.x());
    phi = (p[1] - h_terrain) * n.y();
  };

  Eigen::MatrixXd M;
  Eigen::VectorXd bias;
  Eigen::Matrix<double, 2, Eigen::Dynamic> J;
  Eigen::Vector2d n, t;
  double phi;
  for (int k = 0; k <= N; ++k)
    for (int c = 0; c < nc; ++c) {
      contact_frame(plan.trajectory[k].q, c, n, t, J, phi);
      worse(out.penetration, -phi);
    }
  for (int k = 0; k < N; ++k) {
    const Knot& a = plan.trajectory[k];
    const Knot& b = plan.trajectory[k + 1];
    model.MassMatrix(a.q.data(), M);
    model.Bias(a.q.data(), a.v.data(), bias);
    // Stewart–Trinkle residual, velocity and position levels (59.2.2).
    Eigen::VectorXd r = M * (b.v - a.v) - h * (B * a.u - bias);
    for (int c = 0; c < nc; ++c) {
      contact_frame(a.q, c, n, t, J, phi);
      r -= J.transpose() * (n * a.lambda_n[c] + t * a.lambda_t[c]);
    }
    worse(out.dynamics_residual, r.cwiseAbs().maxCoeff());
    worse(out.dynamics_residual, (b.q - a.q - h * b.v).cwiseAbs().maxCoeff());
    for (int c = 0; c < nc; ++c) {
      const double ln = a.lambda_n[c], lt = a.lambda_t[c];
      contact_frame(b.q, c, n, t, J, phi);
      const double vt = t.dot(J * b.v);
      worse(out.negative_normal_impulse, -ln);
      worse(out.complementarity_violation, std::abs(phi * ln));
      // Coulomb cone and maximum dissipation (59.2.4): |lambda_t| <= mu lambda_n,
      // friction never pushes along the slip, and slipping puts it on the cone.
      worse(out.friction_violation, std::abs(lt) - spec.mu * ln);
      worse(out.friction_violation, lt * vt);
      worse(out.complementarity_violation, std::abs(vt) * std::max(0.0, spec.mu * ln - std::abs(lt)));
    }
  }
  out.valid = out.dynamics_residual <= tol.dynamics && out.complementarity_violation <= tol.complementarity &&
              out.penetration <= tol.penetration && out.friction_violation <= tol.friction &&
              out.negative_normal_impulse <= tol.penetration;
  return out;
}

}  // namespace footfall::cito
