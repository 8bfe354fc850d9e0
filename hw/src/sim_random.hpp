#pragma once
// Counter-based random numbers for the simulator: value k of stream (seed, tag) is a
// pure function of its arguments, so parallel loops draw the same numbers at any
// thread count (DESIGN.md, "Determinism").
#include <cmath>
#include <cstdint>

namespace vantage::hw::detail {

inline std::uint64_t mix(std::uint64_t z) {  // splitmix64 finaliser
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline std::uint64_t hash(std::uint64_t seed, std::uint64_t tag, std::uint64_t k) {
  return mix(mix(seed ^ mix(tag)) ^ k);
}

/// Uniform in (0, 1].
inline double uniform(std::uint64_t seed, std::uint64_t tag, std::uint64_t k) {
  return (static_cast<double>(hash(seed, tag, k) >> 11) + 1.0) * 0x1.0p-53;
}

/// Standard normal (Box-Muller over two uniforms of the same counter).
inline double gaussian(std::uint64_t seed, std::uint64_t tag, std::uint64_t k) {
  const double u1 = uniform(seed, tag, 2 * k), u2 = uniform(seed, tag, 2 * k + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

/// Stream tags, one per use, so that no two uses share numbers.
enum Tag : std::uint64_t { scan_noise = 1, scan_fail, odo_run, odo_step, gps_noise, gps_sky,
                           compass_noise, wifi_noise };

}  // namespace vantage::hw::detail
