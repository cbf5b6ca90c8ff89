#include "footfall/gateway/portfolio.h"

#include <algorithm>

#include "footfall/cito/text.h"

namespace footfall::gateway {

std::vector<Variant> ExpandPortfolio(const std::string& request_id, const PortfolioConfig& config,
                                     int num_warm_candidates, size_t max_job_id_bytes, bool gait_given) {
  std::vector<Variant> out;
  auto add = [&](const std::string& strategy, const std::string& backend, int start, int seed) {
    Variant v;
    v.job_id = cito::DerivedText(request_id, "/" + std::to_string(out.size()), max_job_id_bytes);
    v.strategy = strategy;
    v.backend = backend;
    v.warm_candidate = start;
    v.seed = static_cast<unsigned>(seed);
    out.push_back(std::move(v));
  };
  const int warm = std::min(num_warm_candidates, std::max(0, config.max_warm_candidates));
  if (!config.strategies.empty() && !config.backends.empty())
    for (int w = 0; w < warm; ++w) add(config.strategies.front(), config.backends.front(), w, 0);
  if (config.cold_start || warm == 0)
    for (int seed = 0; seed < std::max(1, config.seeds); ++seed)
      for (const auto& strategy : config.strategies)
        for (const auto& backend : config.backends) add(strategy, backend, -1, seed);
  if (gait_given && config.weigh_gaits && !config.strategies.empty() && !config.backends.empty()) {
    add(config.strategies.front(), config.backends.front(), -1, 0);
    out.back().discover_gait = true;
  }
  return out;
}

}  // namespace footfall::gateway
