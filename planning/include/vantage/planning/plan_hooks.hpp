#pragma once
// How a long planning call reports progress and learns it is cancelled (the
// interrupter pattern of DESIGN.md): the jobs layer binds these to its JobContext.
#include <cstdint>
#include <functional>

namespace vantage::planning {

struct PlanHooks {
  /// Polled between units of work, from worker threads; true stops the call with a
  /// Cancelled Error. Must be thread-safe.
  std::function<bool()> cancelled;
  /// Units (candidates evaluated) finished, from worker threads. Must be thread-safe.
  std::function<void(std::uint64_t)> add_done;
  /// The total number of units as far as known (it grows with targeted candidates).
  std::function<void(std::uint64_t)> set_total;

  bool stop() const { return cancelled && cancelled(); }
  void done(std::uint64_t n) const {
    if (add_done) add_done(n);
  }
  void total(std::uint64_t n) const {
    if (set_total) set_total(n);
  }
  /// Throws a Cancelled Error when cancelled.
  void throw_if_cancelled() const;
};

}  // namespace vantage::planning
