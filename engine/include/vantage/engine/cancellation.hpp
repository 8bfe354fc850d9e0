#pragma once
// A cancellation flag shared between whoever may cancel (a signal handler, the CLI,
// a test) and the jobs that poll it. Copies share the same flag. Thread-safe.
#include <atomic>
#include <memory>

namespace vantage {

class CancellationToken {
 public:
  CancellationToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  void cancel() const noexcept { flag_->store(true, std::memory_order_relaxed); }
  bool cancelled() const noexcept { return flag_->load(std::memory_order_relaxed); }
  /// The raw flag, e.g. for a signal handler that may only touch a lock-free atomic.
  std::atomic<bool>* flag() const noexcept { return flag_.get(); }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
};

}  // namespace vantage
