#include "child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace vantage::test {

namespace {
std::atomic<int> counter{0};
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

VantageProcess::VantageProcess(const std::vector<std::string>& args, std::optional<rlim_t> file_size_limit) {
  out_path_ = (std::filesystem::temp_directory_path() /
               ("vantage-child-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".out"))
                  .string();
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return;
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  started_ = now_s();
  pid_ = ::fork();
  if (pid_ == 0) {
    // Only async-signal-safe calls between fork and exec.
    ::dup2(fds[1], STDERR_FILENO);
    const int out = ::open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, STDOUT_FILENO);
    const int in = ::open("/dev/null", O_RDONLY);
    ::dup2(in, STDIN_FILENO);
    if (file_size_limit) {
      const rlimit lim{*file_size_limit, *file_size_limit};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  err_fd_ = fds[0];
}

VantageProcess::~VantageProcess() {
  if (pid_ > 0 && status_ < 0) {
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
  }
  if (err_fd_ >= 0) ::close(err_fd_);
  std::error_code ec;
  std::filesystem::remove(out_path_, ec);
}

bool VantageProcess::read_some(double timeout_s) {
  if (err_fd_ < 0) return false;
  pollfd p{err_fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout_s * 1000));
  if (r <= 0) return r == 0;  // nothing yet: not the end
  char buf[4096];
  const ::ssize_t n = ::read(err_fd_, buf, sizeof buf);
  if (n <= 0) {
    ::close(err_fd_);
    err_fd_ = -1;
    return false;
  }
  err_.append(buf, static_cast<std::size_t>(n));
  const double t = now_s() - started_;
  for (std::size_t nl; (nl = err_.find('\n', split_)) != std::string::npos; split_ = nl + 1)
    lines_.push_back({t, err_.substr(split_, nl - split_)});
  return true;
}

bool VantageProcess::wait_for_line(const std::string& text, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    // Whole lines only, each searched once.
    while (scanned_ < lines_.size())
      if (lines_[scanned_++].text.find(text) != std::string::npos) return true;
    const double left = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    if (left <= 0 || err_fd_ < 0) return false;
    read_some(std::min(left, 0.5));
  }
}

void VantageProcess::read_for(double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (err_fd_ >= 0) {
    const double left = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    if (left <= 0) return;
    read_some(left);
  }
}

bool VantageProcess::set_file_size_limit(rlim_t bytes) {
  const rlimit lim{bytes, bytes};
  return ::prlimit(pid_, RLIMIT_FSIZE, &lim, nullptr) == 0;
}

void VantageProcess::signal(int sig) {
  if (pid_ > 0 && status_ < 0) ::kill(pid_, sig);
}

bool VantageProcess::running() {
  if (status_ >= 0) return false;
  read_some(0);
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) != pid_) return true;
  status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  while (err_fd_ >= 0) read_some(1.0);
  return false;
}

int VantageProcess::wait() {
  if (status_ >= 0) return status_;
  while (err_fd_ >= 0) read_some(1.0);
  int st = 0;
  ::waitpid(pid_, &st, 0);
  status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return status_;
}

std::string VantageProcess::out() const {
  std::ifstream in(out_path_, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ScopedFileSizeLimit::ScopedFileSizeLimit(rlim_t bytes) {
  ::getrlimit(RLIMIT_FSIZE, &old_);
  old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
  rlimit lower = old_;
  lower.rlim_cur = bytes;
  ::setrlimit(RLIMIT_FSIZE, &lower);
}

ScopedFileSizeLimit::~ScopedFileSizeLimit() {
  ::setrlimit(RLIMIT_FSIZE, &old_);
  ::signal(SIGXFSZ, old_handler_);
}

std::vector<std::string> vantage_args(const std::string& args) {
  std::vector<std::string> out{VANTAGE_CLI_PATH};
  std::istringstream words(args);
  for (std::string w; words >> w;) out.push_back(w);
  return out;
}

std::uintmax_t file_size_or_zero(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : n;
}

std::vector<std::string> temporaries_under(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path().string());
  return out;
}

}  // namespace vantage::test
