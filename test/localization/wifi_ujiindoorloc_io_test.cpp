// The UJIIndoorLoc reader: plain and gzipped files give the same data; bad lines are
// named by file, line and column (issue 6, "Real data").
#include <gtest/gtest.h>

#include <set>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/localization/wifi_ujiindoorloc.hpp"
#include "wifi_uji_fixture.hpp"

namespace vantage::localization {
namespace {

using test::TempDir;

std::string bad_input_message(const std::string& path) {
  try {
    read_ujiindoorloc(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return {};
}

TEST(WifiUjiReader, PlainAndGzipGiveTheSameRows) {
  TempDir dir;
  const auto rows = test::uji_toy_rows();
  const std::string text = test::uji_text(rows);
  test::write_text(dir.file("a.csv"), text);
  test::write_gz(dir.file("a.csv.gz"), text);
  const UjiDataset plain = read_ujiindoorloc(dir.file("a.csv"));
  const UjiDataset gz = read_ujiindoorloc(dir.file("a.csv.gz"));
  ASSERT_EQ(plain.size(), rows.size());
  EXPECT_EQ(plain.fingerprints.access_points, 16u);
  EXPECT_EQ(plain.access_points.front(), "WAP001");
  EXPECT_EQ(plain.fingerprints.rssi, gz.fingerprints.rssi);
  EXPECT_EQ(plain.fingerprints.x, gz.fingerprints.x);
  EXPECT_EQ(plain.building, gz.building);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(plain.fingerprints.row(i)[0], static_cast<float>(rows[i].rssi[0]));
    EXPECT_DOUBLE_EQ(plain.fingerprints.x[i], rows[i].lon);
    EXPECT_DOUBLE_EQ(plain.fingerprints.y[i], rows[i].lat);
    EXPECT_EQ(plain.floor[i], rows[i].floor);
    EXPECT_EQ(plain.building[i], rows[i].building);
    EXPECT_EQ(plain.phone[i], rows[i].phone);
    EXPECT_EQ(plain.user[i], rows[i].user);
    EXPECT_EQ(plain.timestamp[i], rows[i].timestamp);
    EXPECT_EQ(plain.fingerprints.region[i], -1);
  }
}

TEST(WifiUjiReader, AcceptsCrlfAndTrailingBlankLine) {
  TempDir dir;
  std::string text = test::uji_text(test::uji_toy_rows());
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  test::write_text(dir.file("crlf.csv"), crlf + "\r\n");
  EXPECT_EQ(read_ujiindoorloc(dir.file("crlf.csv")).size(), test::uji_toy_rows().size());
}

TEST(WifiUjiReader, BadLinesNameFileLineAndColumn) {
  TempDir dir;
  const auto rows = test::uji_toy_rows();
  const std::string header = test::uji_header(16);
  std::string line2 = test::uji_line(rows[0]);
  std::string short_line = test::uji_line(rows[1]);
  short_line.erase(short_line.rfind(','));  // drops TIMESTAMP: one column short
  short_line += "\n";
  test::write_text(dir.file("short.csv"), header + line2 + short_line);
  std::string m = bad_input_message(dir.file("short.csv"));
  EXPECT_NE(m.find("short.csv:3"), std::string::npos) << m;
  EXPECT_NE(m.find("expected 25 columns, found 24"), std::string::npos) << m;

  std::string word = line2;
  word.replace(word.find(',') + 1, 3, "abc");  // column 2 (WAP002) was "100"
  test::write_gz(dir.file("word.csv.gz"), header + line2 + line2 + word);
  m = bad_input_message(dir.file("word.csv.gz"));
  EXPECT_NE(m.find("word.csv.gz:4"), std::string::npos) << m;
  EXPECT_NE(m.find("column 2 (WAP002): 'abc' is not a number"), std::string::npos) << m;

  test::UjiRow loud = rows[0];
  loud.rssi[1] = 7;  // no RSSI is above 0 dBm, and 7 is not the "not detected" 100
  const std::string positive = test::uji_line(loud);
  test::write_text(dir.file("rssi.csv"), header + positive);
  m = bad_input_message(dir.file("rssi.csv"));
  EXPECT_NE(m.find("rssi.csv:2"), std::string::npos) << m;
  EXPECT_NE(m.find("neither <= 0 dBm nor 100"), std::string::npos) << m;

  std::string floor = test::uji_line(rows[0]);
  const std::size_t lat_end = [&] {
    std::size_t p = 0;
    for (int i = 0; i < 18; ++i) p = floor.find(',', p) + 1;
    return p;
  }();
  floor.replace(lat_end, floor.find(',', lat_end) - lat_end, "1.5");  // FLOOR, column 19
  test::write_text(dir.file("floor.csv"), header + floor);
  m = bad_input_message(dir.file("floor.csv"));
  EXPECT_NE(m.find("column 19 (FLOOR): '1.5' is not an integer"), std::string::npos) << m;
}

TEST(WifiUjiReader, BadFilesAreNamed) {
  TempDir dir;
  std::string m = bad_input_message(dir.file("missing.csv.gz"));
  EXPECT_NE(m.find("missing.csv.gz"), std::string::npos) << m;
  EXPECT_NE(m.find("no such"), std::string::npos) << m;

  test::write_text(dir.file("empty.csv"), "");
  m = bad_input_message(dir.file("empty.csv"));
  EXPECT_NE(m.find("empty.csv:1"), std::string::npos) << m;

  std::string header = test::uji_header(4);
  header.replace(header.find("LATITUDE"), 8, "LAT");
  test::write_text(dir.file("header.csv"), header);
  m = bad_input_message(dir.file("header.csv"));
  EXPECT_NE(m.find("header.csv:1"), std::string::npos) << m;
  EXPECT_NE(m.find("LAT"), std::string::npos) << m;

  test::write_text(dir.file("nodata.csv"), test::uji_header(4));
  m = bad_input_message(dir.file("nodata.csv"));
  EXPECT_NE(m.find("no data rows"), std::string::npos) << m;
}

TEST(WifiUjiReader, ReadsThePublishedTrainingFile) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "wifi/ujiindoorloc-training.csv.gz");
  const UjiDataset d = read_ujiindoorloc(path);
  EXPECT_EQ(d.size(), 19937u);
  EXPECT_EQ(d.fingerprints.access_points, 520u);
  EXPECT_EQ(d.access_points.back(), "WAP520");
  EXPECT_EQ(uji_regions(d).size(), 13);  // the README's 13 building/floor classes
  EXPECT_EQ(std::set<int>(d.building.begin(), d.building.end()).size(), 3u);
  // First data row: ..., -7541.2643, 4864920.7782, 2, 1, 106, 2, 2, 23, 1371713733.
  EXPECT_NEAR(d.fingerprints.x[0], -7541.2643, 1e-4);
  EXPECT_NEAR(d.fingerprints.y[0], 4864920.7782, 1e-4);
  EXPECT_EQ(d.floor[0], 2);
  EXPECT_EQ(d.building[0], 1);
  EXPECT_EQ(d.space[0], 106);
  EXPECT_EQ(d.user[0], 2);
  EXPECT_EQ(d.phone[0], 23);
  EXPECT_EQ(d.timestamp[0], 1371713733);
}

}  // namespace
}  // namespace vantage::localization
