#pragma once
// The state of one Engine::run(): every job's bookkeeping and the scheduling rules
// (dependency counting, outcome propagation, the one-device-job-at-a-time queue).
// Private to the engine.
//
// Locking: everything marked "guarded" is only touched with `mu` held. A JobState is
// reached through a stable pointer (std::deque never moves its elements), but the
// deque itself is only indexed with `mu` held, because submit() may grow it.
// Lifetime: run() owns the RunState and destroys it on return. Every enqueued task is
// counted in `in_flight_` until its last touch of the state, and run() waits for the
// count to reach zero as well as for every job to finish: nothing of a run (its
// state, the jobs' exceptions) outlives run() or dies on a worker thread.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <tbb/task_arena.h>

#include "vantage/engine/engine.hpp"

namespace vantage::detail {

struct JobState {
  JobId id = 0;
  std::string name;  // immutable after creation
  ResourceClass resource = ResourceClass::cpu;
  JobFunction fn;  // owned by the worker that runs it; released when it returns

  std::vector<JobId> dependents;  // guarded
  std::size_t waiting = 0;        // deps not finished yet; guarded
  JobOutcome blocked = JobOutcome::pending;  // skipped/cancelled when a dep says so; guarded
  JobOutcome outcome = JobOutcome::pending;  // guarded; final once set
  bool launched = false;                     // guarded

  // Written by the worker before it takes `mu` to finish the job.
  std::string error;
  std::exception_ptr exception;
  JobMetrics metrics;

  // Read by progress snapshots while the job runs.
  std::atomic<bool> running{false};
  std::atomic<std::uint64_t> units_done{0}, units_total{0};
};

/// Throws BadInput naming the job when one of spec.deps is not below graph_size.
void check_deps(const JobSpec& spec, std::size_t graph_size);

class RunState {
 public:
  struct Arenas {
    tbb::task_arena* cpu;
    tbb::task_arena* io;
    int cpu_threads;  // also the offset of io lanes in JobMetrics::thread
    int io_threads;
  };

  RunState(Arenas arenas, const RunOptions& options);

  /// Adds the graph's jobs and starts those without dependencies.
  void start(const JobGraph& graph);
  /// JobContext::submit: adds a job while the graph runs.
  JobId submit(JobSpec spec);
  /// Blocks the caller until every job has finished, calling on_progress about every
  /// interval (and once at the end). Rethrows what on_progress threw, after the wait.
  void wait(const RunOptions& options);
  /// Every job's report, in id order; call once, after wait(): it moves the jobs'
  /// names and errors out.
  RunReport take_report();

  bool cancelled() const noexcept {
    return token_.cancelled() || aborted_.load(std::memory_order_relaxed);
  }
  double seconds_since_start() const;

 private:
  using Launches = std::vector<JobState*>;                      // to enqueue, unlocked
  using Worklist = std::vector<std::pair<JobState*, JobOutcome>>;  // to finish, locked

  JobState& add_locked(JobSpec spec, Worklist& worklist, Launches& launches);
  void resolve_locked(JobState& job, Worklist& worklist, Launches& launches);
  void drain_locked(Worklist& worklist, Launches& launches);
  void release_device_locked(Worklist& worklist, Launches& launches);
  void launch(const Launches& launches);
  void execute(JobState& job);
  ProgressSnapshot snapshot_locked() const;
  bool idle_locked() const { return finished_ == jobs_.size() && in_flight_ == 0; }

  Arenas arenas_;
  CancellationToken token_;
  bool measure_cpu_time_;
  std::atomic<bool> aborted_{false};  // set when on_progress threw
  std::chrono::steady_clock::time_point start_time_;

  mutable std::mutex mu_;
  std::condition_variable done_cv_;
  std::deque<JobState> jobs_;             // guarded (indexing)
  std::size_t finished_ = 0;              // guarded
  std::size_t in_flight_ = 0;             // tasks launched and not yet done; guarded
  bool device_busy_ = false;              // guarded
  std::deque<JobState*> device_queue_;    // ready device jobs; guarded
  std::exception_ptr first_error_;        // guarded
  std::string first_failed_job_;          // guarded
};

}  // namespace vantage::detail
