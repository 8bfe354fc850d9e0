// Fuzz target: the TSPLIB reader (planning/src/tsp_tsplib.cpp), then the instance's
// distance matrix and, for small instances, the solver on it.
#include "fuzz_support.hpp"
#include "vantage/planning/tsp.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  const std::string path = fuzz::write_input(fuzz::text_of(data, size), "input.tsp");
  return fuzz::expect_bad_input_only([&] {
    const planning::TsplibInstance inst = planning::read_tsplib(path);
    if (inst.x.size() > 64) return;  // the reader is the target, not the solver's speed
    const planning::DistanceMatrix d = inst.distances();
    d.validate();
    planning::TspConfig config;
    config.kicks = 20;
    config.restarts = 1;
    planning::solve_tsp(d, config);
  });
}
