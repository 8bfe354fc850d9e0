// Fuzz target: the XYZ point reader (storage/src/point_io_xyz.cpp) through read_points().
#include "fuzz_support.hpp"
#include "vantage/storage/point_io.hpp"
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  const std::string path = fuzz::write_input(fuzz::text_of(data, size), "input.xyz");
  // Both modes: invalid points are an error, or dropped and counted.
  fuzz::expect_bad_input_only([&] { read_points(path); });
  return fuzz::expect_bad_input_only([&] { read_points(path, {.drop_invalid = true}); });
}
