#pragma once
// Helpers for the point file tests: error checks, binary fixtures, random clouds.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <random>
#include <string>
#include <string_view>

#include "vantage/engine/error.hpp"
#include "vantage/storage/point_io.hpp"

namespace vantage::test {

/// Success when fn() throws a vantage::Error of kind BadInput whose message contains
/// every one of `parts`.
template <class F>
::testing::AssertionResult throws_bad_input(F&& fn, std::initializer_list<std::string_view> parts) {
  try {
    fn();
  } catch (const vantage::Error& e) {
    if (e.kind() != vantage::ErrorKind::BadInput) {
      return ::testing::AssertionFailure() << "kind is not BadInput: " << e.what();
    }
    const std::string msg = e.what();
    for (const auto part : parts) {
      if (msg.find(part) == std::string::npos) {
        return ::testing::AssertionFailure()
               << "message \"" << msg << "\" lacks \"" << part << "\"";
      }
    }
    return ::testing::AssertionSuccess() << msg;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "not a vantage::Error: " << e.what();
  }
  return ::testing::AssertionFailure() << "nothing was thrown";
}

/// Builds binary fixtures value by value, in either byte order.
struct Bytes {
  std::string data;
  bool big_endian = false;

  template <class T>
  Bytes& put(T value) {
    char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (big_endian != (std::endian::native == std::endian::big)) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    data.append(b, sizeof(T));
    return *this;
  }
  Bytes& text(std::string_view s) {
    data += s;
    return *this;
  }
};

/// A random cloud with awkward float values (full mantissas, tiny, huge, negative).
inline vantage::PointCloud random_cloud(std::size_t n, bool intensity, bool normals,
                                        std::uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-500.0f, 500.0f), unit(-1.0f, 1.0f);
  vantage::PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    float x = coord(rng);
    if (i % 7 == 3) x = 1.1754944e-38f * (1 + static_cast<float>(i));
    if (i % 11 == 5) x = -3.0e38f;
    c.x.push_back(x);
    c.y.push_back(coord(rng) * 1e-3f);
    c.z.push_back(coord(rng) * 1e5f);
    if (intensity) c.intensity.push_back(std::abs(unit(rng)) * 4096.0f);
    if (normals) {
      c.nx.push_back(unit(rng));
      c.ny.push_back(unit(rng));
      c.nz.push_back(unit(rng));
    }
  }
  return c;
}

/// Bit-for-bit equality of every field.
inline void expect_same(const vantage::PointCloud& a, const vantage::PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.nx, b.nx);
  EXPECT_EQ(a.ny, b.ny);
  EXPECT_EQ(a.nz, b.nz);
  EXPECT_EQ(a.time, b.time);
}

}  // namespace vantage::test
