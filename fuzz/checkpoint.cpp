// Fuzz target: the mission checkpoint JSON (jobs/src/mission_state_read.cpp) as
// `vantage mission --resume` reads it from the store.
#include "fuzz_support.hpp"
#include "vantage/jobs/mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  return fuzz::expect_bad_input_only(
      [&] { jobs::check_mission_checkpoint(std::string(fuzz::text_of(data, size)), "input.vantage"); });
}
