#include "footfall/cito/mpcc/mpcc.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace footfall::cito {

namespace {
std::vector<int> WithSlack(const LocalFunction& f, int slack) {
  std::vector<int> v = f.vars();
  v.push_back(slack);
  return v;
}
}  // namespace

SlackDifference::SlackDifference(std::shared_ptr<LocalFunction> f, int slack)
    : LocalFunction(f->name(), 1, WithSlack(*f, slack)), f_(std::move(f)) {
  if (f_->rows() != 1) throw std::invalid_argument(name() + ": lifted function must be scalar");
  buffer_.resize(static_cast<size_t>(f_->cols()) * f_->cols());
}

void SlackDifference::Evaluate(const double* x, double* y) const {
  f_->Evaluate(x, y);
  y[0] -= x[f_->cols()];
}

void SlackDifference::Jacobian(const double* x, double* y, double* J) const {
  f_->Jacobian(x, y, J);  // J has rows == 1: J[c] for c < n
  y[0] -= x[f_->cols()];
  J[f_->cols()] = -1.0;
}

void SlackDifference::Hessian(const double* x, const double* w, double* H) const {
  const int n = f_->cols(), N = n + 1;
  f_->Hessian(x, w, buffer_.data());
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) H[i + j * N] = (i < n && j < n) ? buffer_[i + j * n] : 0.0;
}

bool SlackDifference::PatternDerivatives(const double* x, const double* w, double* y, double* J,
                                         double* H) const {
  const int n = f_->cols(), N = n + 1;
  if (!f_->PatternDerivatives(x, w, y, J, buffer_.data())) return false;
  y[0] -= x[n];
  J[n] = -1.0;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) H[i + j * N] = (i < n && j < n) ? buffer_[i + j * n] : 0.0;
  return true;
}

void Mpcc::AddComplementarity(const std::string& name, int a, int b) {
  const int n = nlp_.num_variables();
  if (a < 0 || a >= n || b < 0 || b >= n)
    throw std::invalid_argument("complementarity " + name + ": bad variable indices");
  nlp_.x_lower()[a] = std::max(nlp_.x_lower()[a], 0.0);
  nlp_.x_lower()[b] = std::max(nlp_.x_lower()[b], 0.0);
  pairs_.push_back({name, a, b, nullptr, nullptr});
}

int Mpcc::AddLiftedSlack(const std::string& name, std::shared_ptr<LocalFunction> f, double initial) {
  const int s = nlp_.AddVariableSet(name, 1, 0.0, kInf, initial);
  slacks_.emplace_back(s, f);
  nlp_.AddConstraint(std::make_shared<SlackDifference>(std::move(f), s), 0.0, 0.0);
  return s;
}

void Mpcc::AddComplementarity(const std::string& name, std::shared_ptr<LocalFunction> G,
                              std::shared_ptr<LocalFunction> H) {
  if (!G || !H || G->rows() != 1 || H->rows() != 1)
    throw std::invalid_argument("complementarity " + name + ": G and H must be scalar functions");
  const int a = AddLiftedSlack(name + ".G", G);
  const int b = AddLiftedSlack(name + ".H", H);
  AddComplementarity(name, a, b);
  pairs_.back().G = std::move(G);
  pairs_.back().H = std::move(H);
}

namespace {
double EvaluateAt(const LocalFunction& f, const double* x) {
  std::vector<double> local(f.cols());
  for (int i = 0; i < f.cols(); ++i) local[i] = x[f.vars()[i]];
  double y = 0.0;
  f.Evaluate(local.data(), &y);
  return y;
}
}  // namespace

std::pair<double, double> Mpcc::PairValues(int i, const double* x, bool on_functions) const {
  const ComplementarityPair& p = pairs_[i];
  const double g = on_functions && p.G ? EvaluateAt(*p.G, x) : x[p.a];
  const double h = on_functions && p.H ? EvaluateAt(*p.H, x) : x[p.b];
  return {g, h};
}

ComplementarityMeasure Mpcc::Measure(const double* x, bool on_functions) const {
  ComplementarityMeasure m;
  for (int i = 0; i < static_cast<int>(pairs_.size()); ++i) {
    const auto [g, h] = PairValues(i, x, on_functions);
    double r = std::abs(std::min(g, h));
    if (!std::isfinite(g) || !std::isfinite(h)) r = kInf;
    if (m.worst_pair < 0 || r > m.natural_residual) {
      m.natural_residual = r;
      m.worst_pair = i;
    }
    m.sign_violation = std::max({m.sign_violation, -g, -h});
    m.product = std::max(m.product, std::abs(g * h));
  }
  return m;
}

Eigen::VectorXd Mpcc::ExpandUserStart(const Eigen::VectorXd& user_x) const {
  if (user_x.size() != num_user_variables())
    throw std::invalid_argument("start point has " + std::to_string(user_x.size()) + " entries, the problem has " +
                                std::to_string(num_user_variables()) + " user variables");
  std::vector<bool> is_slack(nlp_.num_variables(), false);
  for (const auto& sf : slacks_) is_slack[sf.first] = true;
  Eigen::VectorXd x = nlp_.x_initial();
  for (int i = 0, k = 0; i < nlp_.num_variables(); ++i)
    if (!is_slack[i]) x[i] = user_x[k++];
  InitializeSlacks(x);
  return x;
}

double Mpcc::MaxComplementarityViolation(const double* x) const {
  double v = 0.0;
  for (const auto& p : pairs_) v = std::max({v, std::abs(x[p.a] * x[p.b]), -x[p.a], -x[p.b]});
  return v;
}

}  // namespace footfall::cito

namespace footfall::cito {
void Mpcc::InitializeSlacks(Eigen::VectorXd& x) const {
  std::vector<double> local;
  for (const auto& [s, f] : slacks_) {
    local.resize(f->cols());
    for (int i = 0; i < f->cols(); ++i) local[i] = x[f->vars()[i]];
    double y = 0.0;
    f->Evaluate(local.data(), &y);
    x[s] = std::isfinite(y) ? std::max(y, 0.0) : 0.0;
  }
}
}  // namespace footfall::cito
