// Fuzz target: the command-line specifications: --pose (parse_pose), --from/--to/
// --start and --at (parse_numbers, as the cli passes them), --inject
// (hw::parse_faults). The first byte picks the parser, the rest is the flag's value.
#include "fuzz_support.hpp"
#include "vantage/hw/sim_models.hpp"
#include "vantage/storage/pose.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  if (size == 0) return 0;
  const std::string text(fuzz::text_of(data + 1, size - 1));
  return fuzz::expect_bad_input_only([&] {
    switch (data[0] % 4) {
      case 0: parse_pose(text, "--pose"); break;
      case 1: parse_numbers(text, "--from", 2, 2, "X,Y"); break;
      case 2: parse_numbers(text, "--at", 2, 3, "X,Y[,HEADING]"); break;
      default: hw::parse_faults(text); break;
    }
  });
}
