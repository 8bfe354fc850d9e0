#include "vantage/storage/store_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>

#include "vantage/engine/error.hpp"

namespace vantage {

namespace {

struct Held {
  int fd = -1;
  ~Held() { ::close(fd); }  // releases the flock
};

std::mutex registry_mutex;
std::map<std::string, std::weak_ptr<Held>>& registry() {
  static std::map<std::string, std::weak_ptr<Held>> held;
  return held;
}

/// The holder's pid as it wrote it into the lock file, or "" when unreadable.
std::string holder_of(int fd) {
  char buf[32] = {};
  const ::ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  if (n <= 0) return {};
  std::string pid(buf, static_cast<std::size_t>(n));
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.find_first_not_of("0123456789") == std::string::npos ? pid : std::string();
}

}  // namespace

std::string StoreWriterLock::lock_file(const std::string& store_path) { return store_path + ".lock"; }

StoreWriterLock::StoreWriterLock(const std::string& store_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path key = fs::weakly_canonical(fs::absolute(store_path, ec), ec);
  if (key.empty()) key = store_path;
  std::lock_guard<std::mutex> guard(registry_mutex);
  auto& held = registry();
  if (auto it = held.find(key.string()); it != held.end())
    if (auto lock = it->second.lock()) {
      held_ = lock;
      return;
    }
  const std::string lock_path = lock_file(store_path);
  auto lock = std::make_shared<Held>();
  lock->fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock->fd < 0)
    throw bad_input("cannot create the store's lock file " + lock_path + ": " + std::strerror(errno),
                    {.file = store_path});
  while (::flock(lock->fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    if (errno == EWOULDBLOCK) {
      const std::string pid = holder_of(lock->fd);
      throw runtime_failure("store in use by another writer" + (pid.empty() ? std::string() : " (process " + pid + ")") +
                                "; wait for it to end, or stop it, and try again",
                            {.file = store_path});
    }
    throw runtime_failure(std::string("cannot lock the store for writing: ") + std::strerror(errno),
                          {.file = store_path});
  }
  // Who holds it, for the message of the next writer; a failure to say so (a full disk)
  // does not matter.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock->fd, 0) == 0) {
    [[maybe_unused]] const ::ssize_t n = ::pwrite(lock->fd, pid.data(), pid.size(), 0);
  }
  held[key.string()] = lock;
  held_ = lock;
}

}  // namespace vantage
