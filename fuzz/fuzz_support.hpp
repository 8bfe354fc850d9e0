#pragma once
// Shared by the fuzz targets (fuzz/README.md). Each target defines
// LLVMFuzzerTestOneInput: libFuzzer calls it in the clang build, replay_main.cpp calls
// it on the committed corpus and regressions in the ordinary build, under ctest.
//
// The oracle: a reader either accepts its input or throws a BadInput vantage::Error.
// Anything else is a finding: another exception (std::bad_alloc, std::length_error,
// nlohmann's, std::invalid_argument) ends in std::terminate, a Runtime or Cancelled
// Error aborts here, and crashes, sanitizer reports, timeouts and memory beyond
// -rss_limit_mb are libFuzzer's own findings.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace vantage::fuzz {

/// The input as text.
inline std::string_view text_of(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Writes the input to `name` in a folder of this process (under /dev/shm when there is
/// one) and returns its path: for the readers that take a path.
std::string write_input(std::string_view bytes, const std::string& name);

/// The folder write_input() writes to.
std::string scratch_dir();

/// Runs `read`; returns normally on success or on a BadInput Error, aborts with the
/// message on any other vantage::Error. Other exceptions pass through (terminate).
template <class F>
int expect_bad_input_only(F&& read);

[[noreturn]] void unexpected_error(const char* kind, const char* what);

}  // namespace vantage::fuzz

#include "vantage/engine/error.hpp"

template <class F>
int vantage::fuzz::expect_bad_input_only(F&& read) {
  try {
    read();
  } catch (const vantage::Error& e) {
    if (e.kind() != vantage::ErrorKind::BadInput)
      unexpected_error(e.kind() == vantage::ErrorKind::Runtime ? "Runtime" : "Cancelled", e.what());
  }
  return 0;
}
