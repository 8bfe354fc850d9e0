#pragma once
// A `vantage` child process for the field-machine tests (issue 17, section 4): started
// without a shell, optionally under a file-size limit (RLIMIT_FSIZE, set in the child
// before exec), its stderr read line by line so that a test can act when the mission
// reaches a phase (send a signal, lower the limit), its stdout kept in a file.
#include <sys/resource.h>
#include <sys/types.h>

#include <chrono>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vantage::test {

class VantageProcess {
 public:
  /// Starts `vantage ARGS...`; stdout goes to a temporary file (stdout()).
  explicit VantageProcess(const std::vector<std::string>& args, std::optional<rlim_t> file_size_limit = {});
  ~VantageProcess();  ///< kills a child still running (SIGKILL) and reaps it
  VantageProcess(const VantageProcess&) = delete;
  VantageProcess& operator=(const VantageProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// Reads stderr until a line contains `text` (true) or the child closes it or
  /// `timeout_s` passes (false).
  bool wait_for_line(const std::string& text, double timeout_s = 120);
  /// Keeps reading stderr for `seconds` (so that the child never blocks on it).
  void read_for(double seconds);
  /// Lowers (or raises) the running child's RLIMIT_FSIZE (prlimit(2)).
  bool set_file_size_limit(rlim_t bytes);
  void signal(int sig);
  /// True while the child runs (reaps it when it has ended).
  bool running();
  /// Reads stderr to its end and reaps the child: the exit status, 128 + N when signal N
  /// ended it.
  int wait();
  const std::string& err() const { return err_; }  ///< stderr read so far
  struct Line {
    double t = 0;  ///< seconds after the start when the line was read
    std::string text;
  };
  const std::vector<Line>& lines() const { return lines_; }  ///< stderr's whole lines so far
  std::string out() const;                          ///< stdout, once wait() returned

 private:
  /// Reads what is there within `timeout_s`; false at the end of stderr.
  bool read_some(double timeout_s);
  pid_t pid_ = -1;
  int err_fd_ = -1;
  int status_ = -1;
  std::string err_, out_path_;
  std::vector<Line> lines_;
  std::size_t split_ = 0;    ///< err_ before this is in lines_
  std::size_t scanned_ = 0;  ///< lines_ before this were searched by wait_for_line
  double started_ = 0;
};

/// Lowers this process's soft RLIMIT_FSIZE to `bytes` and ignores SIGXFSZ until it goes
/// out of scope, so that writes beyond it fail with EFBIG as on a full disk (the hard
/// limit stays, so the soft one can be raised again).
class ScopedFileSizeLimit {
 public:
  explicit ScopedFileSizeLimit(rlim_t bytes);
  ~ScopedFileSizeLimit();
  ScopedFileSizeLimit(const ScopedFileSizeLimit&) = delete;
  ScopedFileSizeLimit& operator=(const ScopedFileSizeLimit&) = delete;

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

/// `vantage` as argv: the executable and the words of `args` (split at spaces; no
/// quoting: the test paths have none).
std::vector<std::string> vantage_args(const std::string& args);

/// The size of a file, 0 when missing.
std::uintmax_t file_size_or_zero(const std::string& path);

/// The temporaries (`*.tmp*`) under `dir`, recursively: a run must leave none.
std::vector<std::string> temporaries_under(const std::string& dir);

}  // namespace vantage::test
