#include <algorithm>

#include "vantage/engine/engine.hpp"
#include "vantage/engine/error.hpp"

namespace vantage {

const char* to_string(ResourceClass r) noexcept {
  switch (r) {
    case ResourceClass::cpu: return "cpu";
    case ResourceClass::io: return "io";
    case ResourceClass::device: return "device";
  }
  return "unknown";
}

const char* to_string(JobOutcome o) noexcept {
  switch (o) {
    case JobOutcome::pending: return "pending";
    case JobOutcome::succeeded: return "succeeded";
    case JobOutcome::failed: return "failed";
    case JobOutcome::skipped: return "skipped";
    case JobOutcome::cancelled: return "cancelled";
  }
  return "unknown";
}

void JobContext::throw_if_cancelled() const {
  if (cancelled()) throw Error(ErrorKind::Cancelled, "cancelled", ErrorLocation{.job = name()});
}

void RunReport::rethrow_if_failed() const {
  if (first_error) {
    try {
      std::rethrow_exception(first_error);
    } catch (const Error& e) {
      ErrorLocation where = e.where();
      where.job = first_failed_job;
      throw Error(e.kind(), e.detail(), std::move(where));
    } catch (const std::exception& e) {
      throw runtime_failure(e.what(), ErrorLocation{.job = first_failed_job});
    } catch (...) {
      throw runtime_failure("unknown exception", ErrorLocation{.job = first_failed_job});
    }
  }
  if (cancelled) throw Error(ErrorKind::Cancelled, "cancelled");
}

std::size_t RunReport::count(JobOutcome o) const noexcept {
  return static_cast<std::size_t>(
      std::count_if(jobs.begin(), jobs.end(), [o](const JobReport& j) { return j.outcome == o; }));
}

}  // namespace vantage
