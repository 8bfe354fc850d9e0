// Scanner constraints with hand-computed answers (seed section 4.1).
#include "vantage/planning/constraints.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vantage/engine/error.hpp"

namespace vantage::planning {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// A wall along the x axis from (x0, 0) to (x1, 0), facing +y.
BoundaryEdge wall(double x0 = 0, double x1 = 10) {
  BoundaryEdge e;
  e.a = Point2(x0, 0);
  e.b = Point2(x1, 0);
  e.length = x1 - x0;
  e.dir = Point2(1, 0);
  e.normal = Point2(0, 1);
  return e;
}

ScannerModel unconstrained() {
  ScannerModel m;
  m.min_range = 0;
  m.max_range = 1000;
  m.max_grazing = 90 * kDeg;
  return m;
}

double window_length(const ScanWindow& w) {
  double sum = 0;
  for (int i = 0; i < w.count; ++i) sum += w.parts[i].length();
  return sum;
}

TEST(ScanWindow, EdgeCrossingTheMaxRangeCircleKeepsTheInsidePart) {
  ScannerModel m = unconstrained();
  m.max_range = 5;
  // One endpoint inside (seed case 2): from (0, 3) the circle meets the wall at x = 4.
  ScanWindow w = scan_window(Point2(0, 3), wall(), m);
  ASSERT_EQ(w.count, 1);
  EXPECT_NEAR(w.parts[0].lo, 0, 1e-12);
  EXPECT_NEAR(w.parts[0].hi, 4, 1e-12);
  // Both endpoints outside, the line crosses the circle (case 3): x in [1, 9].
  w = scan_window(Point2(5, 3), wall(), m);
  ASSERT_EQ(w.count, 1);
  EXPECT_NEAR(w.parts[0].lo, 1, 1e-12);
  EXPECT_NEAR(w.parts[0].hi, 9, 1e-12);
  // Both outside and the line misses the circle: nothing.
  EXPECT_EQ(scan_window(Point2(5, 6), wall(), m).count, 0);
  // Both inside (case 1): all of it.
  m.max_range = 20;
  EXPECT_NEAR(window_length(scan_window(Point2(5, 3), wall(), m)), 10, 1e-12);
}

TEST(ScanWindow, EdgeEntirelyInsideMinRangeIsDropped) {
  ScannerModel m = unconstrained();
  m.min_range = 6;  // the farthest wall point is sqrt(26) = 5.10 m away
  EXPECT_EQ(scan_window(Point2(5, 1), wall(), m).count, 0);
  // Partly inside: |u| >= sqrt(2^2 - 1^2) around the foot at x = 5.
  m.min_range = 2;
  const ScanWindow w = scan_window(Point2(5, 1), wall(), m);
  ASSERT_EQ(w.count, 2);
  EXPECT_NEAR(w.parts[0].hi, 5 - std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(w.parts[1].lo, 5 + std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(window_length(w), 10 - 2 * std::sqrt(3.0), 1e-12);
}

TEST(ScanWindow, GrazingAngleSeventyDegreesSeesSixtyNineNotSeventyOne) {
  ScannerModel m = unconstrained();
  m.max_grazing = 70 * kDeg;
  const double D = 2;
  const ScanWindow w = scan_window(Point2(0, D), wall(0, 20), m);
  ASSERT_EQ(w.count, 1);
  // cos(theta) = D / R, so theta <= 70 deg where |u| <= D tan(70 deg) = 5.495 m.
  EXPECT_NEAR(w.parts[0].hi, D * std::tan(70 * kDeg), 1e-12);
  const double at69 = D * std::tan(69 * kDeg), at71 = D * std::tan(71 * kDeg);
  EXPECT_LT(at69, w.parts[0].hi);
  EXPECT_GT(at71, w.parts[0].hi);
}

TEST(ScanWindow, FieldOfViewClipsASegmentHalfInsideTheWedge) {
  ScannerModel m = unconstrained();
  m.fov = 90 * kDeg;
  m.heading = -45 * kDeg;  // the wedge spans straight down (-90 deg) to +x (0 deg)
  const ScanWindow w = scan_window(Point2(5, 5), wall(), m);
  ASSERT_EQ(w.count, 1);
  EXPECT_NEAR(w.parts[0].lo, 5, 1e-9);  // the foot, straight below
  EXPECT_NEAR(w.parts[0].hi, 10, 1e-9);
  // Looking straight down with 90 deg: x in [0, 10] exactly (|u| <= 5 tan 45).
  m.heading = -90 * kDeg;
  EXPECT_NEAR(window_length(scan_window(Point2(5, 5), wall(), m)), 10, 1e-9);
  // Looking away with 270 deg: the 90 deg wedge around straight down is blind,
  // |u| < 5 around the foot at x = 15 of a wall from -10 to 20.
  m.heading = 90 * kDeg;
  m.fov = 270 * kDeg;
  const ScanWindow two = scan_window(Point2(5, 5), wall(-10, 20), m);
  ASSERT_EQ(two.count, 2);
  EXPECT_NEAR(two.parts[0].lo, 0, 1e-9);
  EXPECT_NEAR(two.parts[0].hi, 10, 1e-9);
  EXPECT_NEAR(two.parts[1].lo, 20, 1e-9);
  EXPECT_NEAR(two.parts[1].hi, 30, 1e-9);
}

TEST(ScanWindow, BackFaceAndEdgeOnAreInvisible) {
  const ScannerModel m = unconstrained();
  EXPECT_EQ(scan_window(Point2(5, -2), wall(), m).count, 0);
  EXPECT_EQ(scan_window(Point2(15, 0), wall(), m).count, 0);
  EXPECT_NEAR(window_length(scan_window(Point2(5, 2), wall(), m)), 10, 1e-12);
}

TEST(ScanWindow, ClipKeepsOnlyTheWindowPartsOfAPiece) {
  ScannerModel m = unconstrained();
  m.min_range = 2;
  const ScanWindow w = scan_window(Point2(5, 1), wall(), m);
  std::vector<EdgePiece> out;
  clip_to_window(3, 2.0, 8.0, w, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].edge, 3u);
  EXPECT_NEAR(out[0].lo, 2.0, 1e-12);
  EXPECT_NEAR(out[0].hi, 5 - std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(out[1].lo, 5 + std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(out[1].hi, 8.0, 1e-12);
}

TEST(ScannerModel, ValidateNamesTheBadField) {
  ScannerModel m;
  m.max_grazing = 95 * kDeg;
  try {
    m.validate();
    FAIL() << "expected a BadInput error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("scanner.max_grazing"), std::string::npos) << e.what();
  }
  m = ScannerModel{};
  m.max_range = 0.5;  // below min_range
  EXPECT_THROW(m.validate(), Error);
  m = ScannerModel{};
  m.fov = 0;
  EXPECT_THROW(m.validate(), Error);
  EXPECT_NO_THROW(ScannerModel{}.validate());
}

}  // namespace
}  // namespace vantage::planning
