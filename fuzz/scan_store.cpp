// Fuzz target: a scan store opened from bytes (storage/src/scan_store*.cpp): the file
// is opened read-only, listed, checked (SQLite's integrity, every record against its
// chunks, every chunk's checksum and zstd frame) and every scan read, as `store ls`,
// `store check` and `store export` do; then the mission checkpoint it holds, if any,
// read back as --resume does.
#include "fuzz_support.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/storage/scan_store.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  const std::string path = fuzz::write_input(fuzz::text_of(data, size), "input.vantage");
  return fuzz::expect_bad_input_only([&] {
    const ScanStore store(path, {.read_only = true});
    store.check();
    for (const ScanInfo& s : store.scans()) store.read_scan(s.id);
    if (const auto saved = store.checkpoint("mission")) jobs::check_mission_checkpoint(*saved, path);
  });
}
