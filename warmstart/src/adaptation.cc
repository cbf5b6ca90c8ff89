#include "footfall/warmstart/adaptation.h"

#include <suitesparse/cholmod.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "footfall/cito/terrain/contact_geometry.h"

namespace footfall::warmstart {

namespace {

// Linear interpolation of a per-knot (or per-step) sequence at fractional position pos in [0, n-1].
Eigen::VectorXd Lerp(const std::vector<const Eigen::VectorXd*>& seq, double pos) {
  const int n = static_cast<int>(seq.size());
  pos = std::clamp(pos, 0.0, static_cast<double>(n - 1));
  const int i = std::min(static_cast<int>(std::floor(pos)), n - 2 < 0 ? 0 : n - 2);
  if (n == 1) return *seq[0];
  const double a = pos - i;
  return (1.0 - a) * *seq[i] + a * *seq[i + 1];
}

void RederiveVelocities(cito::Plan& plan, double dt) {
  for (size_t k = 1; k < plan.trajectory.size(); ++k)
    plan.trajectory[k].v = (plan.trajectory[k].q - plan.trajectory[k - 1].q) / dt;
}

// The rows the projection holds: the time stepping, and the final velocity goal where it is a
// row (the variational integrator's last-step motion, FinalVelocity and FinalEquilibrium) and
// not a variable bound that adaptation sets exactly.
bool IsDynamicsRow(const std::string& name) {
  for (const char* prefix : {"TimeSteppingDynamics", "SemiImplicitEuler", "DiscreteEulerLagrange", "FinalVelocity",
                             "FinalEquilibrium"})
    if (name.rfind(prefix, 0) == 0) return true;
  return false;
}

}  // namespace

cito::Plan Resample(const cito::Plan& plan, int steps, double dt) {
  if (plan.trajectory.size() < 2) throw std::invalid_argument("Resample: the plan has fewer than 2 knots");
  if (steps <= 0 || !(dt > 0)) throw std::invalid_argument("Resample: steps and dt must be positive");
  const int n_old = static_cast<int>(plan.trajectory.size()) - 1;
  const double dt_old = plan.dt > 0 ? plan.dt : (plan.trajectory.back().t - plan.trajectory.front().t) / n_old;
  // The same grid: the plan as it is. (Re-derived as chords, a variational plan's knot velocities,
  // which precede the knot's impulse, would no longer close its own dynamics.)
  if (steps == n_old && std::abs(dt - dt_old) <= 1e-12 * dt) {
    cito::Plan same = plan;
    same.dt = dt;
    return same;
  }
  const double time_scale = (n_old * dt_old) / (steps * dt);  // T_old / T_new
  std::vector<const Eigen::VectorXd*> q, u, ln, lt;
  for (int k = 0; k <= n_old; ++k) q.push_back(&plan.trajectory[k].q);
  for (int k = 0; k < n_old; ++k) {
    u.push_back(&plan.trajectory[k].u);
    ln.push_back(&plan.trajectory[k].lambda_n);
    lt.push_back(&plan.trajectory[k].lambda_t);
  }
  cito::Plan out;
  out.model = plan.model;
  out.integrator = plan.integrator;
  out.input_interpolation = plan.input_interpolation;
  out.dt = dt;
  out.trajectory.resize(steps + 1);
  // Impulses are force x dt (59.2.2): interpolate the force, multiply by the new dt.
  const double impulse_scale = dt / dt_old;
  for (int k = 0; k <= steps; ++k) {
    cito::Knot& kn = out.trajectory[k];
    kn.t = k * dt;
    kn.q = Lerp(q, static_cast<double>(k) / steps * n_old);
    // Step quantities live on the interval k -> k+1: sample at its midpoint.
    const double mid = (k + 0.5) / steps * n_old - 0.5;
    if (k < steps) {
      kn.u = Lerp(u, mid);
      kn.lambda_n = Lerp(ln, mid) * impulse_scale;
      kn.lambda_t = Lerp(lt, mid) * impulse_scale;
    } else {
      kn.u = Eigen::VectorXd::Zero(plan.trajectory[0].u.size());
      kn.lambda_n = Eigen::VectorXd::Zero(plan.trajectory[0].lambda_n.size());
      kn.lambda_t = Eigen::VectorXd::Zero(plan.trajectory[0].lambda_t.size());
    }
    kn.phi = plan.trajectory[std::min(n_old, static_cast<int>(std::lround(static_cast<double>(k) / steps * n_old)))].phi;
  }
  out.trajectory[0].v = plan.trajectory[0].v * time_scale;
  RederiveVelocities(out, dt);
  return out;
}

cito::Plan ShiftTowards(const cito::Plan& plan, const cito::ProblemDefinition& from,
                        const cito::ProblemDefinition& to) {
  cito::Plan out = plan;
  const int N = static_cast<int>(out.trajectory.size()) - 1;
  const cito::CitoSpec& s = to.spec;
  const Eigen::Index nq = s.q_initial.size();
  if (N < 1) throw std::invalid_argument("ShiftTowards: the plan has fewer than 2 knots");
  for (const cito::Knot& kn : out.trajectory)  // every knot: the stance test reads each q
    if (kn.q.size() != nq) throw std::invalid_argument("ShiftTowards: state size differs");
  Eigen::VectorXd d0 = Eigen::VectorXd::Zero(nq), dN = Eigen::VectorXd::Zero(nq);
  const Eigen::VectorXd& q0 = out.trajectory[0].q;
  const Eigen::VectorXd& qN = out.trajectory[N].q;
  for (Eigen::Index i = 0; i < nq; ++i) {
    if (std::isfinite(s.q_initial[i])) d0[i] = s.q_initial[i] - q0[i];
    if (std::isfinite(s.q_final[i])) dN[i] = s.q_final[i] - qN[i];
  }
  // A free final height (planar models: q[1] is the base height) follows the terrain under the
  // feet that stand at the end: h_to(foot after the shift) - h_from(foot before it).
  if (nq > 1 && !std::isfinite(s.q_final[1])) {
    const cito::ContactModel& m = *to.model;
    const Eigen::VectorXd qN_new = qN + dN;
    double sum = 0.0;
    int standing = 0;
    for (int c = 0; c < m.num_contacts(); ++c) {
      double p_old[2], p_new[2];
      m.ContactPoint(qN.data(), c, p_old);
      m.ContactPoint(qN_new.data(), c, p_new);
      const double h_old = from.spec.terrain.Height(p_old[0]);
      if (p_old[1] - m.contact_radius(c) - h_old > 0.05) continue;  // airborne at the end: no terrain to follow
      const double h_new = s.terrain.Height(p_new[0]);
      sum += h_new - h_old;
      ++standing;
    }
    if (standing > 0) dN[1] = sum / standing;
  }
  // No change (the same boundary conditions): the plan as it is. Re-derived as chords, a
  // variational plan's knot velocities (before the knot's impulse) no longer close its dynamics:
  // a library plan adapted to its own problem started 2.9 N s off, the projection left 1.1, and
  // the warm solve ended with a plan that tunnels. (Shifted by the blend's rate instead of
  // re-derived, the shifted step of HopperShiftKeepsTheStanceAndWarmSolveStartsLate took 3208
  // warm iterations against 412 cold, so a real shift keeps the chords.)
  if (d0.isZero() && dN.isZero()) return out;
  // The change is applied while the robot is airborne: a foot that stands at the start (or the
  // end) must not move. The weight ramps from the last knot of the initial stance to the first of
  // the final stance, and is linear over the whole horizon when the plan never leaves the ground.
  // A knot stands when a contact is within kStandingGap of the terrain or its impulse pushes
  // (impulse k acts on knot k + 1): by the gap alone, a variational plan that lifts its foot 1 mm
  // in its first step (before any impulse) would have no initial stance.
  constexpr double kStandingGap = 0.01;  // m
  const cito::ContactModel& fm = *from.model;
  auto stands = [&](int k) {
    for (int c = 0; c < fm.num_contacts(); ++c)
      if (cito::EvaluateContact(fm, from.spec.terrain, out.trajectory[k].q.data(), c).phi <= kStandingGap) return true;
    return k > 0 && out.trajectory[k - 1].lambda_n.size() > 0 && out.trajectory[k - 1].lambda_n.maxCoeff() > 1e-6;
  };
  int lift = 0, land = N;
  if (stands(0))
    while (lift < N && stands(lift + 1)) ++lift;  // q_lift is the last knot on the ground
  if (stands(N))
    while (land > 0 && stands(land - 1)) --land;  // q_land is the first knot of the final stance
  if (land <= lift) lift = 0, land = N;
  for (int k = 0; k <= N; ++k) {
    const double sk = std::clamp(static_cast<double>(k - lift) / (land - lift), 0.0, 1.0);
    out.trajectory[k].q += (1.0 - sk) * d0 + sk * dN;
  }
  RederiveVelocities(out, s.dt);
  for (Eigen::Index i = 0; i < nq; ++i) {
    if (std::isfinite(s.v_initial[i])) out.trajectory[0].v[i] = s.v_initial[i];
    if (std::isfinite(s.v_final[i])) out.trajectory[N].v[i] = s.v_final[i];
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Gauss–Newton projection with CHOLMOD.

struct DynamicsProjection::Impl {
  const cito::Problem* nlp = nullptr;
  std::vector<const cito::LocalFunction*> blocks;
  std::vector<int> row_offset;  // per block, in the stacked residual
  std::vector<double> target;   // per stacked row: the middle of its bounds (0 for the dynamics)
  int rows = 0;
  std::vector<int> free_column;  // global variable -> column of J, -1 if fixed or unused
  std::vector<int> column_variable;
  mutable cholmod_common common;
  mutable cholmod_triplet* triplet = nullptr;
  mutable cholmod_factor* factor = nullptr;
  // Reused by every Project() step: right-hand side, step, and cholmod_solve2's solution and workspace.
  mutable cholmod_dense *rhs = nullptr, *dx = nullptr, *w = nullptr, *solve_y = nullptr, *solve_e = nullptr;
  mutable Eigen::VectorXd r, x_prev, x_full;
  mutable std::vector<double> local_x, local_y, local_J;
  // 0 for a variable held at a bound it was clipped to (an active bound: the step must not move
  // it), 1 otherwise. Zeroing its column keeps the sparsity pattern of J.
  mutable std::vector<double> weight;

  void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, bool jacobian) const {
    r.resize(rows);
    if (jacobian) triplet->nnz = 0;
    for (size_t b = 0; b < blocks.size(); ++b) {
      const cito::LocalFunction& f = *blocks[b];
      const int m = f.rows(), n = f.cols();
      local_x.resize(n);
      local_y.resize(m);
      for (int j = 0; j < n; ++j) local_x[j] = x[f.vars()[j]];
      if (!jacobian) {
        f.Evaluate(local_x.data(), local_y.data());
      } else {
        local_J.assign(static_cast<size_t>(m) * n, 0.0);
        f.Jacobian(local_x.data(), local_y.data(), local_J.data());
        auto* ti = static_cast<int*>(triplet->i);
        auto* tj = static_cast<int*>(triplet->j);
        auto* tx = static_cast<double*>(triplet->x);
        for (int j = 0; j < n; ++j) {
          const int col = free_column[f.vars()[j]];
          if (col < 0) continue;
          // Every local entry, zero or not: the pattern must not change between factorizations.
          for (int i = 0; i < m; ++i) {
            const size_t t = triplet->nnz++;
            ti[t] = row_offset[b] + i;
            tj[t] = col;
            tx[t] = weight[col] * local_J[static_cast<size_t>(j) * m + i];
          }
        }
      }
      for (int i = 0; i < m; ++i) r[row_offset[b] + i] = local_y[i] - target[row_offset[b] + i];
    }
  }
};

DynamicsProjection::DynamicsProjection(const cito::CitoTranscription& transcription) : impl_(new Impl) {
  Impl& s = *impl_;
  const cito::Problem& nlp = transcription.mpcc().nlp();
  s.nlp = &nlp;
  s.free_column.assign(nlp.num_variables(), -1);
  size_t max_nnz = 0;
  for (const auto& c : nlp.constraints()) {
    if (!IsDynamicsRow(c.function->name())) continue;
    s.blocks.push_back(c.function.get());
    s.row_offset.push_back(s.rows);
    for (int i = 0; i < c.function->rows(); ++i)
      s.target.push_back(0.5 * (nlp.g_lower()[c.row_offset + i] + nlp.g_upper()[c.row_offset + i]));
    s.rows += c.function->rows();
    max_nnz += static_cast<size_t>(c.function->rows()) * c.function->cols();
    for (int v : c.function->vars())
      if (nlp.x_lower()[v] < nlp.x_upper()[v] && s.free_column[v] < 0) {
        s.free_column[v] = static_cast<int>(s.column_variable.size());
        s.column_variable.push_back(v);
      }
  }
  s.weight.assign(s.column_variable.size(), 1.0);
  cholmod_start(&s.common);
  s.common.print = 0;
  s.triplet = cholmod_allocate_triplet(s.rows, s.column_variable.size(), max_nnz, 0, CHOLMOD_REAL, &s.common);
}

DynamicsProjection::~DynamicsProjection() {
  for (cholmod_dense** d : {&impl_->rhs, &impl_->dx, &impl_->w, &impl_->solve_y, &impl_->solve_e})
    if (*d) cholmod_free_dense(d, &impl_->common);
  if (impl_->factor) cholmod_free_factor(&impl_->factor, &impl_->common);
  if (impl_->triplet) cholmod_free_triplet(&impl_->triplet, &impl_->common);
  cholmod_finish(&impl_->common);
  delete impl_;
}

double DynamicsProjection::Residual(const Eigen::VectorXd& x) const {
  Eigen::VectorXd& r = impl_->r;
  impl_->Evaluate(x, r, false);
  return r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
}

ProjectionReport DynamicsProjection::Project(Eigen::VectorXd& x, const ProjectionOptions& options) const {
  Impl& s = *impl_;
  ProjectionReport rep;
  Eigen::VectorXd &r = s.r, &x_prev = s.x_prev, &x_full = s.x_full;
  std::fill(s.weight.begin(), s.weight.end(), 1.0);
  s.Evaluate(x, r, true);
  rep.residual_before = rep.residual_after = r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
  if (s.rows == 0 || s.column_variable.empty()) return rep;
  if (!s.rhs) {
    s.rhs = cholmod_allocate_dense(s.rows, 1, s.rows, CHOLMOD_REAL, &s.common);
    s.dx = cholmod_allocate_dense(s.column_variable.size(), 1, s.column_variable.size(), CHOLMOD_REAL, &s.common);
  }
  auto* d = static_cast<double*>(s.dx->x);
  for (int it = 0; it < options.max_iterations && rep.residual_after > options.tolerance; ++it) {
    cholmod_sparse* J = cholmod_triplet_to_sparse(s.triplet, s.triplet->nnz, &s.common);
    // CHOLMOD factors J J^T + beta I for an unsymmetric J (stype 0): the normal matrix of the
    // minimum-norm step, never formed by hand.
    if (!s.factor) s.factor = cholmod_analyze(J, &s.common);
    double beta[2] = {options.regularization, 0.0};
    const bool ok = s.factor && cholmod_factorize_p(J, beta, nullptr, 0, s.factor, &s.common) &&
                    s.common.status == CHOLMOD_OK;
    if (!ok) {
      rep.factorization_failed = true;
      cholmod_free_sparse(&J, &s.common);
      break;
    }
    std::copy(r.data(), r.data() + s.rows, static_cast<double*>(s.rhs->x));
    std::fill(d, d + s.column_variable.size(), 0.0);  // a failed solve leaves a zero step
    if (cholmod_solve2(CHOLMOD_A, s.factor, s.rhs, nullptr, &s.w, nullptr, &s.solve_y, &s.solve_e, &s.common)) {
      double alpha[2] = {-1.0, 0.0}, zero[2] = {0.0, 0.0};
      cholmod_sdmult(J, 1, alpha, zero, s.w, s.dx, &s.common);  // dx = -J^T w
    }
    x_prev = x;
    int newly_active = 0;
    for (size_t c = 0; c < s.column_variable.size(); ++c) {
      const int v = s.column_variable[c];
      const double lo = s.nlp->x_lower()[v], hi = s.nlp->x_upper()[v], target = x[v] + d[c];
      x[v] = std::clamp(target, lo, hi);
      if (target != x[v] && s.weight[c] != 0.0) {
        s.weight[c] = 0.0;
        ++newly_active;
      }
    }
    cholmod_free_sparse(&J, &s.common);
    s.Evaluate(x, r, true);
    double res = r.cwiseAbs().maxCoeff();
    ++rep.iterations;
    if (!std::isfinite(res) || res > rep.residual_after) {
      // Clipping to the bounds (e.g. lambda_n >= 0) made the step worse: go back and retry with
      // the clipped variables held (a projected Gauss-Newton step on the active set).
      if (newly_active > 0) {
        x = x_prev;
        s.Evaluate(x, r, true);
        continue;
      }
      // Nothing new hit a bound: the full step overshoots the nonlinearity (the guess is far
      // from the dynamics manifold). Halve it until the residual falls; stopping here left
      // some hopper candidates at max |r| 0.7-1.5.
      x_full = x;
      bool improved = false;
      for (double a = 0.5; a >= 1.0 / 64 && !improved; a *= 0.5) {
        x = x_prev + a * (x_full - x_prev);  // between two points inside the bounds: inside them
        s.Evaluate(x, r, false);
        const double ra = r.cwiseAbs().maxCoeff();
        if (std::isfinite(ra) && ra < rep.residual_after) {
          improved = true;
          res = ra;
        }
      }
      if (!improved) x = x_prev;
      s.Evaluate(x, r, true);
      if (!improved) break;
    }
    rep.residual_after = res;
  }
  return rep;
}

// ---------------------------------------------------------------------------------------------

namespace {

Eigen::VectorXd AdaptedVector(const Source& source, const cito::ProblemDefinition& target,
                              const cito::CitoTranscription& transcription) {
  if (!source.plan || !source.problem) throw std::invalid_argument("warm-start source without plan or problem");
  cito::Plan p = Resample(*source.plan, target.spec.steps, target.spec.dt);
  p = ShiftTowards(p, *source.problem, target);
  p.model = target.model->name();
  // GuessFromPlan clips to the bounds: boundary conditions (fixed bounds) become exact here.
  Eigen::VectorXd x = transcription.GuessFromPlan(p);
  // A shifted contact that ends inside the new terrain (a stance on a higher platform) is put
  // back onto it: inside a box the closest face, and with it the impulse's normal, changes from
  // knot to knot, which the projection cannot repair by moving the foot.
  transcription.LiftAboveTerrain(x, 0.0);
  return x;
}

Candidate Finish(Eigen::VectorXd x, const cito::CitoTranscription& transcription,
                 const DynamicsProjection& projection, const ProjectionOptions& options, Candidate c) {
  c.projection = projection.Project(x, options);
  c.plan = transcription.ExtractPlan(x);
  c.plan.status = "warm_start";
  return c;
}

}  // namespace

Candidate AdaptNeighbour(const Source& source, const cito::ProblemDefinition& target,
                         const cito::CitoTranscription& transcription, const DynamicsProjection& projection,
                         const ProjectionOptions& options) {
  Candidate c;
  c.kind = "neighbour";
  c.sources = {source.id};
  c.distances = {source.distance};
  return Finish(AdaptedVector(source, target, transcription), transcription, projection, options, std::move(c));
}

Candidate BlendNeighbours(const std::vector<Source>& sources, const cito::ProblemDefinition& target,
                          const cito::CitoTranscription& transcription, const DynamicsProjection& projection,
                          const ProjectionOptions& options) {
  if (sources.size() < 2) throw std::invalid_argument("a blend needs at least two sources");
  Candidate c;
  c.kind = "blend";
  Eigen::VectorXd x;
  double total = 0.0;
  for (const Source& s : sources) {
    const double w = 1.0 / (s.distance + 0.05);
    const Eigen::VectorXd xi = AdaptedVector(s, target, transcription);
    x = x.size() ? Eigen::VectorXd(x + w * xi) : Eigen::VectorXd(w * xi);
    total += w;
    c.sources.push_back(s.id);
    c.distances.push_back(s.distance);
  }
  x /= total;
  return Finish(std::move(x), transcription, projection, options, std::move(c));
}

}  // namespace footfall::warmstart
