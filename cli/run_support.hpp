#pragma once
// What every command that runs jobs needs: an Engine sized by --threads, RunOptions
// with the --trace file, a progress bar on stderr (only when stderr is a terminal),
// and SIGINT or SIGTERM turned into cancellation of the running graph.
#include <signal.h>

#include <memory>
#include <string>

#include "commands.hpp"
#include "vantage/engine/engine.hpp"

namespace vantage::cli {

class JobRunner {
 public:
  JobRunner(const GlobalOptions& globals, std::string label);
  ~JobRunner();
  Engine& engine() { return *engine_; }
  /// Options to pass to Engine::run / a jobs:: function.
  const RunOptions& options() const { return options_; }
  /// The signal (SIGINT or SIGTERM) that asked to stop, 0 when none came.
  int stop_signal() const;

 private:
  std::unique_ptr<Engine> engine_;
  RunOptions options_;
  std::string label_;
  bool bar_shown_ = false;
  struct sigaction old_sigint_ {}, old_sigterm_ {};  ///< restored by the destructor
};

/// Prints a warning as `vantage: warning: ...` on stderr.
void warn(const std::string& message);

}  // namespace vantage::cli
