#include "vantage/engine/engine.hpp"

#include <optional>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "run_state.hpp"
#include "trace.hpp"
#include "vantage/engine/error.hpp"

namespace vantage {

void EngineConfig::validate() const {
  if (threads < 0) {
    throw bad_input("EngineConfig.threads must be >= 0, got " + std::to_string(threads));
  }
  if (io_threads < 1) {
    throw bad_input("EngineConfig.io_threads must be >= 1, got " + std::to_string(io_threads));
  }
}

JobId JobGraph::add(JobSpec spec) {
  detail::check_deps(spec, specs_.size());
  specs_.push_back(std::move(spec));
  return specs_.size() - 1;
}

struct Engine::Impl {
  explicit Impl(const EngineConfig& config)
      : cpu_threads(config.threads == 0 ? tbb::info::default_concurrency() : config.threads),
        io_threads(config.io_threads),
        // TBB counts the thread that creates work in this limit and starts limit - 1
        // workers (one on a 2-core machine by default). Both arenas reserve no slot for
        // an external thread, so every cpu and io lane must be a worker.
        parallelism(tbb::global_control::max_allowed_parallelism,
                    static_cast<std::size_t>(cpu_threads + io_threads + 1)),
        cpu(cpu_threads, 0),
        io(io_threads, 0) {
    cpu.initialize();
    io.initialize();
  }

  int cpu_threads;
  int io_threads;
  tbb::global_control parallelism;  // declared before the arenas: outlives them
  tbb::task_arena cpu;
  tbb::task_arena io;  // io and device jobs: blocking waits never idle a cpu lane
  std::atomic<bool> running{false};
};

Engine::Engine(EngineConfig config) {
  config.validate();
  impl_ = std::make_unique<Impl>(config);
}

Engine::~Engine() = default;

int Engine::threads() const noexcept { return impl_->cpu_threads; }
int Engine::io_threads() const noexcept { return impl_->io_threads; }

RunReport Engine::run(JobGraph& graph, const RunOptions& options) {
  if (impl_->running.exchange(true)) {
    throw runtime_failure("Engine::run() called while this engine is running a graph");
  }
  struct Release {
    std::atomic<bool>& flag;
    ~Release() { flag.store(false); }
  } release{impl_->running};

  std::optional<detail::TraceFile> trace;
  if (!options.trace_path.empty()) trace.emplace(options.trace_path);

  detail::RunState state(
      detail::RunState::Arenas{&impl_->cpu, &impl_->io, impl_->cpu_threads, impl_->io_threads},
      options);
  state.start(graph);
  state.wait(options);
  RunReport report = state.take_report();
  if (trace) trace->commit(report, impl_->cpu_threads, impl_->io_threads);
  return report;
}

void Engine::execute(const std::function<void()>& fn) { impl_->cpu.execute(fn); }

}  // namespace vantage
