#include "footfall/gateway/portfolio.h"

namespace footfall::gateway {

std::vector<Variant> ExpandPortfolio(const std::string& request_id, const PortfolioConfig& config,
                                     int num_warm_candidates) {
  std::vector<int> starts;
  for (int w = 0; w < num_warm_candidates; ++w) starts.push_back(w);
  if (config.cold_start || num_warm_candidates == 0) starts.push_back(-1);
  std::vector<Variant> out;
  for (int start : starts)
    for (int seed = 0; seed < std::max(1, config.seeds); ++seed)
      for (const auto& strategy : config.strategies)
        for (const auto& backend : config.backends) {
          // A warm start is one guess; seeds only perturb cold starts.
          if (start >= 0 && seed > 0) continue;
          Variant v;
          v.job_id = request_id + "/" + std::to_string(out.size());
          v.strategy = strategy;
          v.backend = backend;
          v.warm_candidate = start;
          v.seed = static_cast<unsigned>(seed);
          out.push_back(std::move(v));
        }
  return out;
}

}  // namespace footfall::gateway
