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
  if (a < 0 || a >= n || b < 0 || b >= n || a == b)
    throw std::invalid_argument("complementarity " + name + ": bad variable indices");
  nlp_.x_lower()[a] = std::max(nlp_.x_lower()[a], 0.0);
  nlp_.x_lower()[b] = std::max(nlp_.x_lower()[b], 0.0);
  pairs_.push_back({name, a, b});
}

int Mpcc::AddLiftedSlack(const std::string& name, std::shared_ptr<LocalFunction> f, double initial) {
  const int s = nlp_.AddVariableSet(name, 1, 0.0, kInf, initial);
  slacks_.emplace_back(s, f);
  nlp_.AddConstraint(std::make_shared<SlackDifference>(std::move(f), s), 0.0, 0.0);
  return s;
}

void Mpcc::AddComplementarity(const std::string& name, std::shared_ptr<LocalFunction> G,
                              std::shared_ptr<LocalFunction> H) {
  const int a = AddLiftedSlack(name + ".G", std::move(G));
  const int b = AddLiftedSlack(name + ".H", std::move(H));
  AddComplementarity(name, a, b);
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
