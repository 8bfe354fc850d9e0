#pragma once
// The job engine (DESIGN.md, "engine/"): a graph of named jobs with dependencies and a
// resource class, run on Intel TBB. The Engine owns every thread Vantage uses: one
// tbb::task_arena for `cpu` jobs (which may run parallel loops inside) and one for
// `io` and `device` jobs, so that blocking I/O never starves computation. At most one
// `device` job runs at a time (the robot and its sensors are one).
//
// Thread-safety: an Engine runs one graph at a time (run() is not reentrant: a second
// concurrent call, or a call from inside a job, throws a Runtime Error). While its job
// runs, a JobContext may be used from any thread (e.g. from inside a parallel loop the
// job started); it must not be used after the job's function returns. JobGraph is not
// thread-safe: build it on one thread, then hand it to run(), which copies its jobs
// (the graph can be run again). RunReport, JobReport and ProgressSnapshot are plain
// values. tbb::global_control is process-wide: Engines alive at the same time share the
// smallest of their thread limits, so create one Engine per process.
//
// Example:
//   vantage::Engine engine({.threads = 4});
//   vantage::JobGraph g;
//   auto load = g.add("load", vantage::ResourceClass::io, {}, [](auto& ctx) { ... });
//   g.add("fit", vantage::ResourceClass::cpu, {load}, [](vantage::JobContext& ctx) {
//     ctx.set_total(n);
//     tbb::parallel_for(...);  // runs in the cpu arena
//   });
//   engine.run(g, {.trace_path = "trace.json"}).rethrow_if_failed();
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vantage/engine/cancellation.hpp"

namespace vantage {

enum class ResourceClass { cpu, io, device };
const char* to_string(ResourceClass r) noexcept;

using JobId = std::size_t;

class JobContext;
using JobFunction = std::function<void(JobContext&)>;

struct JobSpec {
  std::string name;
  JobFunction fn;  ///< may be empty: a no-op job (e.g. a join point)
  std::vector<JobId> deps;
  ResourceClass resource = ResourceClass::cpu;
};

/// skipped: a dependency failed or was skipped, so the job never ran. cancelled: the
/// run was cancelled before the job started, a dependency was cancelled, or the job
/// threw a Cancelled Error (JobContext::throw_if_cancelled).
enum class JobOutcome { pending, succeeded, failed, skipped, cancelled };
const char* to_string(JobOutcome o) noexcept;

/// Per-job metrics. cpu_time_s is the CPU time of the thread that ran the job's
/// function; work the job hands to parallel loops on other threads is in wall time
/// only.
struct JobMetrics {
  double wall_time_s = 0;
  double cpu_time_s = 0;
  std::uint64_t units_done = 0;
  std::uint64_t units_total = 0;
  double start_s = 0;  ///< seconds since run() began
  /// Worker lane that ran it: [0, threads) in the cpu arena, [threads, threads +
  /// io_threads) in the io arena; -1 when the job never ran (skipped, cancelled first).
  int thread = -1;
};

struct JobReport {
  JobId id = 0;
  std::string name;
  ResourceClass resource = ResourceClass::cpu;
  JobOutcome outcome = JobOutcome::pending;
  std::string error;  ///< what() of the exception that failed it
  JobMetrics metrics;
};

/// What run() returns: every job's outcome, in id order, and the first error.
struct RunReport {
  std::vector<JobReport> jobs;
  std::exception_ptr first_error;  ///< the first failing job's exception, or null
  std::string first_failed_job;
  bool cancelled = false;  ///< at least one job ended `cancelled`
  double wall_time_s = 0;

  bool ok() const noexcept { return !first_error && !cancelled; }
  /// Throws the first error as a vantage::Error of the same kind (BadInput stays
  /// BadInput) whose location names the failed job; throws a Cancelled Error when
  /// the run was cancelled; returns when ok().
  void rethrow_if_failed() const;
  std::size_t count(JobOutcome o) const noexcept;
};

/// A snapshot of a running graph, given to RunOptions::on_progress.
struct ProgressSnapshot {
  std::size_t jobs_total = 0, jobs_finished = 0, jobs_running = 0;
  std::uint64_t units_done = 0, units_total = 0;  ///< summed over all jobs that report units
  std::vector<std::string> running;               ///< names of the jobs running now
  double elapsed_s = 0;
};

struct RunOptions {
  /// Polled by jobs through JobContext; cancelling it stops the graph promptly:
  /// jobs not yet started end as `cancelled`, running jobs see cancelled() == true.
  CancellationToken cancel;
  /// Called on the thread that called run(), about every progress_interval, and once
  /// more with the final state before run() returns. If it throws, the run is
  /// cancelled, run() waits for the running jobs and then rethrows that exception.
  std::function<void(const ProgressSnapshot&)> on_progress;
  std::chrono::milliseconds progress_interval{100};
  /// When not empty, a Chrome trace (chrome://tracing, Perfetto) is written here,
  /// through a temporary file renamed at the end (never a partial file). A path that
  /// cannot be created throws a BadInput Error before any job runs.
  std::string trace_path;
  /// Per-job CPU time (JobMetrics::cpu_time_s) costs two clock_gettime(
  /// CLOCK_THREAD_CPUTIME_ID) system calls per job, about 3 us each on some virtual
  /// machines: turn it off for graphs of many microsecond-sized jobs.
  bool measure_cpu_time = true;
};

class JobGraph {
 public:
  /// Adds a job and returns its id (0, 1, 2, ...); every id in spec.deps must already
  /// be in the graph (so a graph is acyclic by construction), else throws BadInput.
  JobId add(JobSpec spec);
  JobId add(std::string name, ResourceClass resource, std::vector<JobId> deps, JobFunction fn) {
    return add(JobSpec{std::move(name), std::move(fn), std::move(deps), resource});
  }
  std::size_t size() const noexcept { return specs_.size(); }
  const JobSpec& spec(JobId id) const { return specs_.at(id); }

 private:
  friend class Engine;
  std::vector<JobSpec> specs_;
};

/// Handed to each running job.
class JobContext {
 public:
  virtual ~JobContext() = default;
  virtual JobId id() const noexcept = 0;
  virtual const std::string& name() const noexcept = 0;
  virtual bool cancelled() const noexcept = 0;
  /// Throws a Cancelled Error when the graph has been cancelled.
  void throw_if_cancelled() const;
  /// Progress of this job in units of its own choosing (points, scans, candidates).
  virtual void set_total(std::uint64_t units) noexcept = 0;
  virtual void add_done(std::uint64_t units) noexcept = 0;
  /// Adds a job to the running graph; its deps may be any job already added,
  /// finished or not (a failed/skipped dep makes the new job skipped, a cancelled one
  /// cancelled). Thread-safe. Throws BadInput for an unknown dep id.
  virtual JobId submit(JobSpec spec) = 0;
};

struct EngineConfig {
  int threads = 0;     ///< cpu worker threads; 0 means all cores
  int io_threads = 2;  ///< threads for io and device jobs
  /// Names the field that is out of range; throws a BadInput Error.
  void validate() const;
};

class Engine {
 public:
  explicit Engine(EngineConfig config = {});
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// cpu worker threads (EngineConfig::threads, 0 resolved to all cores).
  int threads() const noexcept;
  int io_threads() const noexcept;

  /// Runs every job of `graph` (and those submitted while running) in dependency
  /// order, independent jobs in parallel. A job that throws fails; its dependents
  /// are skipped, other jobs still run. Never throws for a job's failure: see
  /// RunReport::rethrow_if_failed(). Throws only for the run itself: a trace path that
  /// cannot be created (BadInput, before any job runs) or written (Runtime), a call
  /// while a run is in progress (Runtime), or what on_progress threw.
  RunReport run(JobGraph& graph, const RunOptions& options = {});

  /// Runs `fn` inside the cpu arena (for parallel loops outside a graph) and returns
  /// when it has; exceptions propagate. Thread-safe.
  void execute(const std::function<void()>& fn);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
