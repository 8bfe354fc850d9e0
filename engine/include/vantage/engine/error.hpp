#pragma once
// The one error type of the project (DESIGN.md, "Errors"). Bad input is an Error of
// kind BadInput that says what is wrong and where (file, line, feature, scan, chunk);
// the CLI prints it as `vantage: error: ...` and exits 2. Failures at run time are
// kind Runtime (exit 1); a cancelled job or graph throws kind Cancelled.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace vantage {

enum class ErrorKind { BadInput, Runtime, Cancelled };

/// Where an error happened. Every field is optional; message() prints those set.
struct ErrorLocation {
  // Default member initializers let callers write designated initializers such as
  // {.file = path, .line = 12} without -Wmissing-field-initializers warnings.
  std::string file{};
  std::optional<std::int64_t> line{};     ///< 1-based line in a text file
  std::optional<std::int64_t> feature{};  ///< 0-based feature index in a map file
  std::string feature_id{};               ///< the feature's own id, when it has one
  std::optional<std::int64_t> scan{};     ///< scan id in a store
  std::optional<std::int64_t> chunk{};    ///< chunk index within a scan
  std::string job{};                      ///< engine job that failed

  /// "file.ply:12: scan 3, chunk 7" style prefix; empty when nothing is set.
  std::string to_string() const;
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string what, ErrorLocation where = {});

  ErrorKind kind() const noexcept { return kind_; }
  const ErrorLocation& where() const noexcept { return where_; }
  /// The message without the location prefix.
  const std::string& detail() const noexcept { return detail_; }

 private:
  ErrorKind kind_;
  std::string detail_;
  ErrorLocation where_;
};

/// Bad user input (exit status 2).
Error bad_input(std::string what, ErrorLocation where = {});
/// Failure at run time (exit status 1).
Error runtime_failure(std::string what, ErrorLocation where = {});

}  // namespace vantage
