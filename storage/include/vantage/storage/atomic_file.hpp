#pragma once
// Output files written through a temporary beside the target and a rename, so that a
// failure never leaves a partial file behind nor damages an existing one; and the one
// way every writer of the project reports a failed write (issue 17: a field machine's
// disk fills up).
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace vantage {

/// `write` fills the stream (binary mode). Throws a BadInput Error naming the path when
/// the file cannot be created (a missing folder, no permission) or put in place, and a
/// Runtime Error naming it when writing fails midway (write_error()); either way the
/// temporary is removed. Exceptions thrown by `write` propagate after the same clean-up.
/// The data reach the disk (fsync) before the rename: after a power loss the file is
/// the old one or the whole new one.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

/// The same for a text already in memory.
void write_file_atomically(const std::string& path, std::string_view text);

/// True for the errno values of a full disk: ENOSPC, EDQUOT, and EFBIG (a file beyond
/// the size limit, RLIMIT_FSIZE; the CLI ignores SIGXFSZ so that the write fails).
bool is_out_of_space(int err) noexcept;

/// The Error for a write to `path` that failed with errno `err`: for a full disk a
/// Runtime Error "no space left on device (while writing ...)", else a Runtime Error
/// "cannot write: <strerror>"; both name the file. `what` says what was being written.
[[noreturn]] void throw_write_error(const std::string& path, int err, const std::string& what = "");

/// write(2) of all `size` bytes, retried after EINTR; throw_write_error() naming
/// `path` when it fails.
void write_all(int fd, const void* data, std::size_t size, const std::string& path);

}  // namespace vantage
