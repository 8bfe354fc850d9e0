#include "run_support.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <iostream>

namespace vantage::cli {

namespace {
// Set by the JobRunner alive (one at a time); the handler only stores, which is
// async-signal-safe (a lock-free atomic and a sig_atomic_t).
std::atomic<bool>* g_cancel_flag = nullptr;
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int signal) {
  if (g_stop_signal == 0) g_stop_signal = signal;  // the first one asked: its exit status
  if (g_cancel_flag) g_cancel_flag->store(true);
}

std::string format_bar(const ProgressSnapshot& s, const std::string& label) {
  const double fraction =
      s.units_total > 0 ? static_cast<double>(s.units_done) / static_cast<double>(s.units_total)
      : s.jobs_total > 0 ? static_cast<double>(s.jobs_finished) / static_cast<double>(s.jobs_total)
                         : 0.0;
  const int width = 30;
  const int filled = static_cast<int>(fraction * width + 0.5);
  std::string bar = "\r" + label + " [";
  for (int i = 0; i < width; ++i) bar += i < filled ? '=' : (i == filled ? '>' : ' ');
  char tail[96];
  std::snprintf(tail, sizeof tail, "] %3d%%  %.1fs  ", static_cast<int>(fraction * 100),
                s.elapsed_s);
  bar += tail;
  if (!s.running.empty()) bar += s.running.front();
  if (bar.size() > 100) bar.resize(100);
  bar += "\033[K";  // clear the rest of the line
  return bar;
}
}  // namespace

JobRunner::JobRunner(const GlobalOptions& globals, std::string label) : label_(std::move(label)) {
  EngineConfig config;
  config.threads = globals.threads;
  engine_ = std::make_unique<Engine>(config);
  options_.trace_path = globals.trace;
  g_cancel_flag = options_.cancel.flag();
  g_stop_signal = 0;
  // SIGINT (Ctrl-C) and SIGTERM (kill, a service manager) both ask to stop: the running
  // graph is cancelled, a mission stops after its current step. SA_RESTART: reads and
  // writes in progress are not cut short by the signal.
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, &old_sigint_);
  ::sigaction(SIGTERM, &sa, &old_sigterm_);
  if (::isatty(STDERR_FILENO)) {
    options_.on_progress = [this](const ProgressSnapshot& s) {
      if (s.elapsed_s < 1.0) return;  // bars only for work longer than a second
      std::cerr << format_bar(s, label_) << std::flush;
      bar_shown_ = true;
    };
  }
}

JobRunner::~JobRunner() {
  if (bar_shown_) std::cerr << "\r\033[K" << std::flush;
  ::sigaction(SIGINT, &old_sigint_, nullptr);  // as they were before this runner
  ::sigaction(SIGTERM, &old_sigterm_, nullptr);
  g_cancel_flag = nullptr;
}

int JobRunner::stop_signal() const { return g_stop_signal; }

void warn(const std::string& message) { std::cerr << "vantage: warning: " << message << "\n"; }

}  // namespace vantage::cli
