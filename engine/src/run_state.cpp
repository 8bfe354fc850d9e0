#include "run_state.hpp"

#include <time.h>

#include <algorithm>

#include "vantage/engine/error.hpp"

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#endif

namespace vantage::detail {
namespace {

// libtbb is not built with ThreadSanitizer, which therefore cannot see that
// arena.enqueue() orders everything the launching thread did before the task runs.
// These annotations tell it, per job, so that TSan reports only real races.
void handoff_release([[maybe_unused]] JobState* job) {
#if defined(__SANITIZE_THREAD__)
  __tsan_release(job);
#endif
}
void handoff_acquire([[maybe_unused]] JobState* job) {
#if defined(__SANITIZE_THREAD__)
  __tsan_acquire(job);
#endif
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// What a finished dependency means for a job still waiting on it: a failed or skipped
// dep skips it (that wins over a cancelled one), a cancelled dep cancels it.
void fold(JobOutcome& blocked, JobOutcome dep) {
  if (dep == JobOutcome::failed || dep == JobOutcome::skipped) {
    blocked = JobOutcome::skipped;
  } else if (dep == JobOutcome::cancelled && blocked != JobOutcome::skipped) {
    blocked = JobOutcome::cancelled;
  }
}

class Context final : public JobContext {
 public:
  Context(RunState& run, JobState& job) : run_(run), job_(job) {}
  JobId id() const noexcept override { return job_.id; }
  const std::string& name() const noexcept override { return job_.name; }
  bool cancelled() const noexcept override { return run_.cancelled(); }
  void set_total(std::uint64_t units) noexcept override {
    job_.units_total.store(units, std::memory_order_relaxed);
  }
  void add_done(std::uint64_t units) noexcept override {
    job_.units_done.fetch_add(units, std::memory_order_relaxed);
  }
  JobId submit(JobSpec spec) override { return run_.submit(std::move(spec)); }

 private:
  RunState& run_;
  JobState& job_;
};

}  // namespace

void check_deps(const JobSpec& spec, std::size_t graph_size) {
  for (JobId dep : spec.deps) {
    if (dep >= graph_size) {
      throw bad_input("depends on job " + std::to_string(dep) +
                          ", which is not in the graph (graph size " +
                          std::to_string(graph_size) + ")",
                      ErrorLocation{.job = spec.name});
    }
  }
}

RunState::RunState(Arenas arenas, const RunOptions& options)
    : arenas_(arenas),
      token_(options.cancel),
      measure_cpu_time_(options.measure_cpu_time),
      start_time_(std::chrono::steady_clock::now()) {}

double RunState::seconds_since_start() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
}

void RunState::start(const JobGraph& graph) {
  Worklist worklist;
  Launches launches;
  {
    std::lock_guard lock(mu_);
    for (JobId id = 0; id < graph.size(); ++id) add_locked(graph.spec(id), worklist, launches);
    drain_locked(worklist, launches);
  }
  launch(launches);
}

JobId RunState::submit(JobSpec spec) {
  Worklist worklist;
  Launches launches;
  JobId id = 0;
  {
    std::lock_guard lock(mu_);
    id = add_locked(std::move(spec), worklist, launches).id;
    drain_locked(worklist, launches);
  }
  launch(launches);
  return id;
}

JobState& RunState::add_locked(JobSpec spec, Worklist& worklist, Launches& launches) {
  check_deps(spec, jobs_.size());
  JobState& job = jobs_.emplace_back();
  job.id = jobs_.size() - 1;
  job.name = std::move(spec.name);
  job.resource = spec.resource;
  job.fn = std::move(spec.fn);
  for (JobId dep : spec.deps) {
    JobState& d = jobs_[dep];
    if (d.outcome != JobOutcome::pending) {
      fold(job.blocked, d.outcome);
    } else {
      d.dependents.push_back(job.id);
      ++job.waiting;
    }
  }
  if (job.waiting == 0) resolve_locked(job, worklist, launches);
  return job;
}

// Called once all of `job`'s deps have finished: it ends without running, waits for
// the device, or is launched.
void RunState::resolve_locked(JobState& job, Worklist& worklist, Launches& launches) {
  JobOutcome outcome = job.blocked;
  if (outcome == JobOutcome::pending && cancelled()) outcome = JobOutcome::cancelled;
  if (outcome != JobOutcome::pending) {
    worklist.emplace_back(&job, outcome);
    return;
  }
  if (job.resource == ResourceClass::device) {
    if (device_busy_) {
      device_queue_.push_back(&job);
      return;
    }
    device_busy_ = true;
  }
  job.launched = true;
  ++in_flight_;
  launches.push_back(&job);
}

// Finishes the jobs in `worklist` and, through an explicit work list rather than
// recursion (a skipped chain may be 10,000 jobs long), every dependent they resolve.
void RunState::drain_locked(Worklist& worklist, Launches& launches) {
  while (!worklist.empty()) {
    auto [job, outcome] = worklist.back();
    worklist.pop_back();
    job->outcome = outcome;
    ++finished_;
    if (outcome == JobOutcome::failed && !first_error_) {
      first_error_ = job->exception;
      first_failed_job_ = job->name;
    }
    if (job->resource == ResourceClass::device && job->launched) {
      release_device_locked(worklist, launches);
    }
    for (JobId id : job->dependents) {
      JobState& dependent = jobs_[id];
      fold(dependent.blocked, outcome);
      if (--dependent.waiting == 0) resolve_locked(dependent, worklist, launches);
    }
    job->dependents = {};
  }
  if (idle_locked()) done_cv_.notify_all();
}

void RunState::release_device_locked(Worklist& worklist, Launches& launches) {
  while (!device_queue_.empty()) {
    JobState* next = device_queue_.front();
    device_queue_.pop_front();
    if (cancelled()) {
      worklist.emplace_back(next, JobOutcome::cancelled);
      continue;
    }
    next->launched = true;  // the device stays busy, now with `next`
    ++in_flight_;
    launches.push_back(next);
    return;
  }
  device_busy_ = false;
}

// Safe without the lock: jobs in `launches` are counted in flight but not enqueued
// yet, so run() cannot return (and destroy this state) before the last enqueue.
void RunState::launch(const Launches& launches) {
  for (JobState* job : launches) {
    tbb::task_arena& arena = job->resource == ResourceClass::cpu ? *arenas_.cpu : *arenas_.io;
    handoff_release(job);
    arena.enqueue([this, job] {
      handoff_acquire(job);
      execute(*job);
    });
  }
}

void RunState::execute(JobState& job) {
  JobOutcome outcome = JobOutcome::cancelled;
  if (!cancelled()) {
    const bool cpu = job.resource == ResourceClass::cpu;
    // TBB gives a one-lane arena two slots, so its lone worker may report index 1:
    // clamp to the lane count (indices are below it for larger arenas).
    const int lanes = cpu ? arenas_.cpu_threads : arenas_.io_threads;
    const int lane = std::clamp(tbb::this_task_arena::current_thread_index(), 0, lanes - 1);
    job.metrics.thread = lane + (cpu ? 0 : arenas_.cpu_threads);
    job.metrics.start_s = seconds_since_start();
    const double cpu_start = measure_cpu_time_ ? thread_cpu_seconds() : 0.0;
    job.running.store(true, std::memory_order_relaxed);
    outcome = JobOutcome::succeeded;
    try {
      if (job.fn) {
        Context context(*this, job);
        // Isolation keeps a job that waits inside its own parallel loop from running
        // another job's loop chunks on its thread meanwhile: that work would count in
        // this job's CPU time and hold it up behind unrelated work. (oneTBB already
        // never starts an enqueued job during such a nested wait.)
        tbb::this_task_arena::isolate([&] { job.fn(context); });
      }
    } catch (const Error& e) {
      job.error = e.what();
      if (e.kind() == ErrorKind::Cancelled) {
        outcome = JobOutcome::cancelled;
      } else {
        outcome = JobOutcome::failed;
        job.exception = std::current_exception();
      }
    } catch (const std::exception& e) {
      outcome = JobOutcome::failed;
      job.error = e.what();
      job.exception = std::current_exception();
    } catch (...) {
      outcome = JobOutcome::failed;
      job.error = "unknown exception";
      job.exception = std::current_exception();
    }
    if (measure_cpu_time_) job.metrics.cpu_time_s = thread_cpu_seconds() - cpu_start;
    job.metrics.wall_time_s = seconds_since_start() - job.metrics.start_s;
    job.running.store(false, std::memory_order_relaxed);
  }
  job.fn = nullptr;  // the job's captures die now, not when the run state does
  Worklist worklist{{&job, outcome}};
  Launches launches;
  {
    std::lock_guard lock(mu_);
    drain_locked(worklist, launches);
    --in_flight_;  // after this, only `launches` may keep this task using the state
    if (idle_locked()) done_cv_.notify_all();
  }
  launch(launches);
}

void RunState::wait(const RunOptions& options) {
  std::unique_lock lock(mu_);
  const auto done = [this] { return idle_locked(); };
  if (!options.on_progress) {
    done_cv_.wait(lock, done);
    return;
  }
  const auto interval = std::max(options.progress_interval, std::chrono::milliseconds(1));
  std::exception_ptr progress_error;
  for (;;) {
    const bool finished = done_cv_.wait_for(lock, interval, done);
    if (!progress_error) {
      const ProgressSnapshot snapshot = snapshot_locked();
      lock.unlock();
      try {
        options.on_progress(snapshot);
      } catch (...) {
        // Jobs may reference the caller's stack, so run() must not return before they
        // end: cancel them instead and rethrow once they have.
        progress_error = std::current_exception();
        aborted_.store(true, std::memory_order_relaxed);
      }
      lock.lock();
    }
    if (finished) break;
  }
  if (progress_error) std::rethrow_exception(progress_error);
}

ProgressSnapshot RunState::snapshot_locked() const {
  ProgressSnapshot s;
  s.jobs_total = jobs_.size();
  s.jobs_finished = finished_;
  for (const JobState& job : jobs_) {
    s.units_done += job.units_done.load(std::memory_order_relaxed);
    s.units_total += job.units_total.load(std::memory_order_relaxed);
    if (job.running.load(std::memory_order_relaxed)) s.running.push_back(job.name);
  }
  s.jobs_running = s.running.size();
  s.elapsed_s = seconds_since_start();
  return s;
}

RunReport RunState::take_report() {
  std::lock_guard lock(mu_);
  RunReport report;
  report.jobs.reserve(jobs_.size());
  for (JobState& job : jobs_) {
    JobReport& r = report.jobs.emplace_back();
    r.id = job.id;
    r.name = std::move(job.name);
    r.resource = job.resource;
    r.outcome = job.outcome;
    r.error = std::move(job.error);
    r.metrics = job.metrics;
    r.metrics.units_done = job.units_done.load(std::memory_order_relaxed);
    r.metrics.units_total = job.units_total.load(std::memory_order_relaxed);
    if (job.outcome == JobOutcome::cancelled) report.cancelled = true;
  }
  report.first_error = first_error_;
  report.first_failed_job = first_failed_job_;
  report.wall_time_s = seconds_since_start();
  return report;
}

}  // namespace vantage::detail
