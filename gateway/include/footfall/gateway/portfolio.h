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
  /// The request gives a gait (contact.phases) and this variant drops it: contact-implicit, the
  /// gait discovered, weighed against the given one (PortfolioConfig::weigh_gaits).
  bool discover_gait = false;
};

/// @brief What to expand a request into.
struct PortfolioConfig {
  std::vector<std::string> strategies{"relax", "alm", "fb"};
  std::vector<std::string> backends{"ipopt"};
  int seeds = 1;            ///< starts per (strategy, backend): seed 0, 1, ...
  bool cold_start = true;   ///< also solve cold when warm-start candidates exist
  int max_warm_candidates = 4;  ///< warm-start candidates used (the service's k nearest + blend)
  /// Weigh a fixed-schedule plan against discovered ones on the same request (59.9): a request
  /// with a gait (contact.phases) also gets one contact-implicit variant; a request without one
  /// gets a phase-based refinement of its first valid discovered gait (GatewayService). Off by
  /// default: each costs one more job (deploy/local.yaml turns it on).
  bool weigh_gaits = false;
};

/// Variants in the order they should be assigned. Warm candidates come first
/// (they are the likeliest to finish early, 59.8), each with the first strategy
/// and backend only: a warm start is one guess, and the cold variants already
/// cover the other strategies, backends and seeds. Job ids are at most `max_job_id_bytes` long
/// (footfall.idl's MAX_ID_BYTES; the gateway passes services::kMaxIdBytes): "<request_id>/<index>"
/// when it fits, else a prefix of the request id and its hash (cito::DerivedText).
/// `gait_given`: the request's problem has contact.phases; with config.weigh_gaits the last
/// variant is then the first strategy and backend, cold, with discover_gait.
std::vector<Variant> ExpandPortfolio(const std::string& request_id, const PortfolioConfig& config,
                                     int num_warm_candidates, size_t max_job_id_bytes = 64, bool gait_given = false);

}  // namespace footfall::gateway
