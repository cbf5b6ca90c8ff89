#include "footfall/cito/models/bouncing_ball.h"

#include <cmath>

namespace footfall::cito {

std::vector<Segment> BouncingBall::Draw(const double* q) const {
  std::vector<Segment> s;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
    s.push_back({{q[0] + p_.radius * std::cos(a0), q[1] + p_.radius * std::sin(a0)},
                 {q[0] + p_.radius * std::cos(a1), q[1] + p_.radius * std::sin(a1)},
                 1.5});
  }
  return s;
}

}  // namespace footfall::cito
