// Fuzz target: the PCD point reader (storage/src/point_io_pcd.cpp) through read_points().
// Covers DATA ascii, binary and binary_compressed (LZF, point_io_lzf.cpp).
#include "fuzz_support.hpp"
#include "vantage/storage/point_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  const std::string path = fuzz::write_input(fuzz::text_of(data, size), "input.pcd");
  // Both modes: invalid points are an error, or dropped and counted.
  fuzz::expect_bad_input_only([&] { read_points(path); });
  return fuzz::expect_bad_input_only([&] { read_points(path, {.drop_invalid = true}); });
}
