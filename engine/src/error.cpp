#include "vantage/engine/error.hpp"

namespace vantage {

std::string ErrorLocation::to_string() const {
  std::string out;
  auto add = [&out](const std::string& part) {
    if (!out.empty()) out += ", ";
    out += part;
  };
  if (!job.empty()) add("job '" + job + "'");
  if (!file.empty()) {
    add(file);
    // Appended in two steps: `":" + std::to_string(...)` trips g++ 12's bogus
    // -Wrestrict warning (GCC PR 105329).
    if (line) {
      out += ':';
      out += std::to_string(*line);
    }
  } else if (line) {
    add("line " + std::to_string(*line));
  }
  if (feature) {
    std::string f = "feature " + std::to_string(*feature);
    if (!feature_id.empty()) f += " (id " + feature_id + ")";
    add(f);
  }
  if (scan) add("scan " + std::to_string(*scan));
  if (chunk) add("chunk " + std::to_string(*chunk));
  return out;
}

namespace {
std::string compose(const std::string& what, const ErrorLocation& where) {
  const std::string prefix = where.to_string();
  return prefix.empty() ? what : prefix + ": " + what;
}
}  // namespace

Error::Error(ErrorKind kind, std::string what, ErrorLocation where)
    : std::runtime_error(compose(what, where)),
      kind_(kind),
      detail_(std::move(what)),
      where_(std::move(where)) {}

Error bad_input(std::string what, ErrorLocation where) {
  return Error(ErrorKind::BadInput, std::move(what), std::move(where));
}

Error runtime_failure(std::string what, ErrorLocation where) {
  return Error(ErrorKind::Runtime, std::move(what), std::move(where));
}

}  // namespace vantage
