#include "vantage/storage/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <streambuf>
#include <vector>

#include "vantage/engine/error.hpp"

namespace vantage {

namespace {

/// A stream buffer over a file descriptor that keeps the first errno of a failed
/// write: std::ofstream loses it (a full disk read as "writing the output file
/// failed", without the cause).
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd), buf_(1 << 16) { setp(buf_.data(), buf_.data() + buf_.size()); }
  int error() const { return error_; }
  bool drain() {
    const char* p = pbase();
    std::size_t left = static_cast<std::size_t>(pptr() - pbase());
    while (left > 0 && error_ == 0) {
      const ::ssize_t n = ::write(fd_, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        error_ = errno;
        break;
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    setp(buf_.data(), buf_.data() + buf_.size());
    return error_ == 0;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  int fd_;
  std::vector<char> buf_;
  int error_ = 0;
};

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

}  // namespace

bool is_out_of_space(int err) noexcept { return err == ENOSPC || err == EDQUOT || err == EFBIG; }

void throw_write_error(const std::string& path, int err, const std::string& what) {
  const std::string writing = what.empty() ? std::string() : " " + what;
  if (is_out_of_space(err)) {
    throw runtime_failure("no space left on device while writing" + (what.empty() ? std::string(" the file") : writing) +
                              " (" + errno_text(err) + ")",
                          {.file = path});
  }
  throw runtime_failure("cannot write" + writing + ": " + errno_text(err), {.file = path});
}

void write_all(int fd, const void* data, std::size_t size, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ::ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw_write_error(path, errno);
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  static std::atomic<unsigned> counter{0};
  // pid and counter keep concurrent writers (threads, processes) off each other's temp.
  const std::string tmp =
      path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    if (is_out_of_space(err)) throw_write_error(path, err);
    throw bad_input("cannot create the output file: " + errno_text(err), {.file = path});
  }
  auto discard = [&] {
    ::close(fd);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
  };
  FdBuf buf(fd);
  {
    std::ostream out(&buf);
    try {
      write(out);
      out.flush();
    } catch (...) {
      discard();
      throw;
    }
  }
  int err = buf.error();
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (err != 0) {
    discard();
    throw_write_error(path, err);
  }
  if (::close(fd) != 0) {
    err = errno;
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw_write_error(path, err);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    throw bad_input("cannot put the output file in place: " + why, {.file = path});
  }
}

void write_file_atomically(const std::string& path, std::string_view text) {
  write_file_atomically(path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

}  // namespace vantage
