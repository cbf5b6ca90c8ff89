/// @file hessian_blocks.cc
/// @brief Cost of the local Jacobians and Hessians of the CITO blocks (planar hopper) and of
/// Problem::JacobianValues / HessianValues for the 40-knot hop, against the plain dense
/// AD1 / AD2 evaluation that AutoDiffFunction used before the jet paths ("DenseAD").
///
/// Build (not part of bench/CMakeLists.txt):
///   g++ -std=c++20 -O3 -DNDEBUG -Iplanners/cito/include -I/usr/include/eigen3 bench/hessian_blocks.cc
///     build/planners/cito/libfootfall_cito.a -lbenchmark -lpthread -o /tmp/hessian_blocks
///   /tmp/hessian_blocks --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "footfall/cito/transcription/cito_blocks.h"
#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/nlp/local_function.h"
#include "footfall/cito/models/planar_hopper.h"

namespace footfall::cito {
namespace {

// The derivatives as AutoDiffFunction computed them before the jet paths: the functor with
// AD1 (Jacobian) and forward-over-forward AD2 over all local variables (Hessian).
template <class F>
class DenseAD {
 public:
  DenseAD(F f, int rows, int cols) : f_(std::move(f)), m_(rows), n_(cols), y1_(rows), x2_(cols), y2_(rows) {}
  void Jacobian(const double* x, double* y, double* J) const {
    AD1 xa[kMaxLocalVars];
    for (int i = 0; i < n_; ++i) xa[i] = AD1(x[i], n_, i);
    f_(xa, y1_.data());
    for (int r = 0; r < m_; ++r) {
      y[r] = y1_[r].value();
      for (int c = 0; c < n_; ++c) J[r + c * m_] = y1_[r].derivatives().size() ? y1_[r].derivatives()[c] : 0.0;
    }
  }
  void Hessian(const double* x, const double* w, double* H) const {
    for (int i = 0; i < n_; ++i) {
      x2_[i].value() = AD1(x[i], n_, i);
      x2_[i].derivatives() = DerivativeVector2::Constant(n_, AD1(0.0, DerivativeVector::Zero(n_)));
      x2_[i].derivatives()[i] = AD1(1.0, DerivativeVector::Zero(n_));
    }
    f_(x2_.data(), y2_.data());
    for (int k = 0; k < n_ * n_; ++k) H[k] = 0.0;
    for (int r = 0; r < m_; ++r) {
      const auto& d = y2_[r].derivatives();
      for (int i = 0; i < d.size(); ++i)
        for (int j = 0; j < d[i].derivatives().size(); ++j) H[i + j * n_] += w[r] * d[i].derivatives()[j];
    }
  }

 private:
  F f_;
  int m_, n_;
  mutable std::vector<AD1> y1_;
  mutable std::vector<AD2> x2_, y2_;
};

struct Hopper {
  std::shared_ptr<PlanarHopper> model = std::make_shared<PlanarHopper>(PlanarHopper::Parameters{});
  Terrain terrain;
};

std::vector<int> Iota(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

std::vector<double> RandomVector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  for (double& e : v) e = u(rng);
  return v;
}

// One block: its AutoDiffFunction (current path) and the dense AD reference.
template <class F>
void JacobianOf(benchmark::State& state, F f, int rows, int cols, bool dense) {
  const AutoDiffFunction<F> fast("block", rows, Iota(cols), f);
  const DenseAD<F> ref(f, rows, cols);
  const std::vector<double> x = RandomVector(cols, 1);
  std::vector<double> y(rows), J(static_cast<size_t>(rows) * cols);
  for (auto _ : state) {
    if (dense) {
      ref.Jacobian(x.data(), y.data(), J.data());
    } else {
      fast.Jacobian(x.data(), y.data(), J.data());
    }
    benchmark::DoNotOptimize(J.data());
  }
}

template <class F>
void HessianOf(benchmark::State& state, F f, int rows, int cols, bool dense) {
  const AutoDiffFunction<F> fast("block", rows, Iota(cols), f);
  const DenseAD<F> ref(f, rows, cols);
  const std::vector<double> x = RandomVector(cols, 1), w = RandomVector(rows, 2);
  std::vector<double> H(static_cast<size_t>(cols) * cols);
  for (auto _ : state) {
    if (dense) {
      ref.Hessian(x.data(), w.data(), H.data());
    } else {
      fast.Hessian(x.data(), w.data(), H.data());
    }
    benchmark::DoNotOptimize(H.data());
  }
}

const Hopper& TheHopper() {
  static const Hopper h;
  return h;
}
TimeSteppingDynamics Dynamics() {
  const Hopper& h = TheHopper();
  return {h.model.get(), &h.terrain, h.model->InputMatrix(), 0.05};
}
SlidingVelocity Sliding() { return {TheHopper().model.get(), &TheHopper().terrain, 0, 1.0}; }
ContactDistance Distance() { return {TheHopper().model.get(), &TheHopper().terrain, 0}; }

void BM_DynamicsJacobian(benchmark::State& s) { JacobianOf(s, Dynamics(), 5, 24, s.range(0)); }
void BM_DynamicsHessian(benchmark::State& s) { HessianOf(s, Dynamics(), 5, 24, s.range(0)); }
void BM_SlidingVelocityJacobian(benchmark::State& s) { JacobianOf(s, Sliding(), 1, 11, s.range(0)); }
void BM_SlidingVelocityHessian(benchmark::State& s) { HessianOf(s, Sliding(), 1, 11, s.range(0)); }
void BM_ContactDistanceJacobian(benchmark::State& s) { JacobianOf(s, Distance(), 1, 5, s.range(0)); }
void BM_ContactDistanceHessian(benchmark::State& s) { HessianOf(s, Distance(), 1, 5, s.range(0)); }
// Argument: 0 = AutoDiffFunction (current), 1 = dense AD reference (before).
BENCHMARK(BM_DynamicsJacobian)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DynamicsHessian)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SlidingVelocityJacobian)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SlidingVelocityHessian)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContactDistanceJacobian)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContactDistanceHessian)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The whole NLP of the 40-knot hop (the /tmp/hop_try "hop" task): what Ipopt calls per iteration.
struct HopNlp {
  HopNlp() {
    CitoSpec s;
    s.model = "planar_hopper";
    s.mu = 0.8;
    s.steps = 40;
    s.dt = 0.05;
    Eigen::VectorXd q0(5), qf(5);
    q0 << 0, 0.55, 0, 0, 0.55;
    qf << 1.0, 0.55, 0, 0, 0.55;
    s.q_initial = q0;
    s.v_initial = Eigen::VectorXd::Zero(5);
    s.q_final = qf;
    s.v_final = Eigen::VectorXd::Zero(5);
    s.weights.effort = Eigen::Vector2d(1e-2, 1e-4);
    s.weights.force_rate = 1e-2;
    transcription = std::make_unique<CitoTranscription>(TheHopper().model, s);
    problem = transcription->mpcc().nlp();
    problem.Finalize();
    x = transcription->InitialGuess();
    const std::vector<double> l = RandomVector(problem.num_constraints(), 3);
    lambda = Eigen::Map<const Eigen::VectorXd>(l.data(), problem.num_constraints());
  }
  std::unique_ptr<CitoTranscription> transcription;
  Problem problem;
  Eigen::VectorXd x, lambda;
};

const HopNlp& TheHop() {
  static const HopNlp hop;
  return hop;
}

void BM_HopJacobianValues(benchmark::State& state) {
  const HopNlp& hop = TheHop();
  std::vector<double> values(hop.problem.jacobian_rows().size());
  for (auto _ : state) {
    hop.problem.JacobianValues(hop.x.data(), values.data());
    benchmark::DoNotOptimize(values.data());
  }
}
void BM_HopHessianValues(benchmark::State& state) {
  const HopNlp& hop = TheHop();
  std::vector<double> values(hop.problem.hessian_rows().size());
  for (auto _ : state) {
    hop.problem.HessianValues(hop.x.data(), 1.0, hop.lambda.data(), values.data());
    benchmark::DoNotOptimize(values.data());
  }
}
BENCHMARK(BM_HopJacobianValues)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HopHessianValues)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace footfall::cito

BENCHMARK_MAIN();
