#pragma once
// Output files written through a temporary beside the target and a rename, so that a
// failure never leaves a partial file behind nor damages an existing one.
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace vantage {

/// `write` fills the stream (binary mode). Throws a BadInput Error naming the path when
/// the file cannot be created (a missing folder, no permission) or put in place, and a
/// Runtime Error when writing fails midway (a full disk); either way the temporary is
/// removed. Exceptions thrown by `write` propagate after the same clean-up.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

/// The same for a text already in memory.
void write_file_atomically(const std::string& path, std::string_view text);

}  // namespace vantage
