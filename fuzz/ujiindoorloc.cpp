// Fuzz target: the UJIIndoorLoc CSV reader (localization/src/wifi_ujiindoorloc_io.cpp).
#include "fuzz_support.hpp"
#include "vantage/localization/wifi_ujiindoorloc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  const std::string path = fuzz::write_input(fuzz::text_of(data, size), "input.csv");
  return fuzz::expect_bad_input_only([&] { localization::read_ujiindoorloc(path); });
}
