// Fuzz target: the binary PLY mesh reader of the model stage (mapping/src/mesh_io.cpp).
#include "fuzz_support.hpp"
#include "vantage/mapping/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  const std::string path = fuzz::write_input(fuzz::text_of(data, size), "input.ply");
  return fuzz::expect_bad_input_only([&] { mapping::read_mesh_ply(path); });
}
