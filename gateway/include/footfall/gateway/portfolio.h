#pragma once
/// @file portfolio.h
/// @brief A request expanded into variants: strategy x backend x warm-start
/// candidate x seed. CITO is local (59.3.5, 59.4): several starts and several
/// complementarity treatments, keeping the best valid plan, is the chapter's
/// remedy for spurious C-stationary solutions.

#include <string>
#include <vector>

namespace footfall::gateway {

/// @brief One variant of a request, solved by one worker as one job.
struct Variant {
  std::string job_id;      ///< "<request_id>/<index>", within max_job_id_bytes (cito::DerivedText)
  std::string strategy;    ///< relax | fb | alm
  std::string backend;     ///< ipopt | nlopt
  int warm_candidate = -1; ///< index into the warm-start candidates; -1 = cold start
  unsigned seed = 0;       ///< 0 = the unperturbed guess
};

/// @brief What to expand a request into.
struct PortfolioConfig {
  std::vector<std::string> strategies{"relax", "alm", "fb"};
  std::vector<std::string> backends{"ipopt"};
  int seeds = 1;            ///< starts per (strategy, backend): seed 0, 1, ...
  bool cold_start = true;   ///< also solve cold when warm-start candidates exist
  int max_warm_candidates = 4;  ///< warm-start candidates used (the service's k nearest + blend)
};

/// Variants in the order they should be assigned. Warm candidates come first
/// (they are the likeliest to finish early, 59.8), each with the first strategy
/// and backend only: a warm start is one guess, and the cold variants already
/// cover the other strategies, backends and seeds. Job ids are at most `max_job_id_bytes` long
/// (footfall.idl's MAX_ID_BYTES; the gateway passes services::kMaxIdBytes): "<request_id>/<index>"
/// when it fits, else a prefix of the request id and its hash (cito::DerivedText).
std::vector<Variant> ExpandPortfolio(const std::string& request_id, const PortfolioConfig& config,
                                     int num_warm_candidates, size_t max_job_id_bytes = 64);

}  // namespace footfall::gateway
