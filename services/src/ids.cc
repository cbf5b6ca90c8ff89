#include "footfall/services/ids.h"

#include "footfall/cito/text.h"

namespace footfall::services {

std::optional<IdError> CheckIds(std::initializer_list<IdField> fields) {
  for (const IdField& f : fields) {
    if (f.value.empty() && !f.may_be_empty) return IdError{f.name, "must not be empty"};
    if (f.value.size() > kMaxIdBytes)
      return IdError{f.name, "is " + std::to_string(f.value.size()) + " bytes, at most " +
                                 std::to_string(kMaxIdBytes) + " (footfall.idl Id): '" + cito::Excerpt(f.value, 24) +
                                 "'"};
  }
  return std::nullopt;
}

std::optional<IdError> CheckIds(const msg::PlanRequest& s) {
  return CheckIds({{"request_id", s.request_id()}, {"client_id", s.client_id(), true}});
}
std::optional<IdError> CheckIds(const msg::Job& s) {
  return CheckIds({{"job_id", s.job_id()}, {"request_id", s.request_id()}, {"worker_id", s.worker_id()}});
}
std::optional<IdError> CheckIds(const msg::JobProgress& s) {
  return CheckIds({{"job_id", s.job_id()}, {"request_id", s.request_id()}, {"worker_id", s.worker_id()}});
}
std::optional<IdError> CheckIds(const msg::JobResult& s) {
  return CheckIds({{"job_id", s.job_id()}, {"request_id", s.request_id()}, {"worker_id", s.worker_id()}});
}
std::optional<IdError> CheckIds(const msg::BestPlan& s) {
  return CheckIds({{"request_id", s.request_id()}, {"job_id", s.job_id(), true}, {"worker_id", s.worker_id(), true}});
}
std::optional<IdError> CheckIds(const msg::WorkerStatus& s) {
  return CheckIds({{"worker_id", s.worker_id()}, {"current_job_id", s.current_job_id(), true}});
}
std::optional<IdError> CheckIds(const msg::ErrorReport& s) {
  return CheckIds({{"request_id", s.request_id(), true}, {"job_id", s.job_id(), true}, {"source", s.source(), true}});
}
std::optional<IdError> CheckIds(const msg::RequestDone& s) {
  return CheckIds({{"request_id", s.request_id(), true}, {"best_job_id", s.best_job_id(), true}});
}
std::optional<IdError> CheckIds(const msg::CancelRequest& s) {
  return CheckIds({{"request_id", s.request_id()}, {"client_id", s.client_id(), true}});
}
std::optional<IdError> CheckIds(const msg::GatewayStatus& s) {
  return CheckIds({{"gateway_id", s.gateway_id()}, {"succeeds", s.succeeds(), true}});
}
std::optional<IdError> CheckIds(const msg::WarmStartQuery& s) { return CheckIds({{"request_id", s.request_id()}}); }
std::optional<IdError> CheckIds(const msg::WarmStartReply& s) {
  if (auto e = CheckIds({{"request_id", s.request_id()}, {"service_id", s.service_id(), true}})) return e;
  for (size_t c = 0; c < s.candidates().size(); ++c) {
    const auto& ids = s.candidates()[c].source_ids();
    for (size_t i = 0; i < ids.size(); ++i) {
      const std::string name = "candidates[" + std::to_string(c) + "].source_ids[" + std::to_string(i) + "]";
      if (auto e = CheckIds({{name.c_str(), ids[i]}})) return e;
    }
  }
  return std::nullopt;
}

std::string DerivedId(const std::string& base, const std::string& suffix) {
  return cito::DerivedText(base, suffix, kMaxIdBytes);
}

}  // namespace footfall::services
