// Reader of the UJIIndoorLoc CSV format (wifi_ujiindoorloc.hpp). zlib's gzread reads
// gzip and plain files alike, so one path serves both; lines are parsed with
// std::from_chars (no locale, no allocation per field).
#include <zlib.h>

#include <array>
#include <charconv>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string_view>

#include "vantage/engine/error.hpp"
#include "vantage/localization/wifi_ujiindoorloc.hpp"

namespace vantage::localization {

namespace {

constexpr std::array<const char*, 9> kTrailing = {"LONGITUDE", "LATITUDE", "FLOOR", "BUILDINGID", "SPACEID",
                                                  "RELATIVEPOSITION", "USERID", "PHONEID", "TIMESTAMP"};

/// Reads a (possibly gzipped) text file line by line.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path) {
    file_ = gzopen(path.c_str(), "rb");
    if (!file_) throw bad_input("cannot open UJIIndoorLoc file", {.file = path});
    gzbuffer(file_, 1 << 17);
  }
  ~LineReader() {
    if (file_) gzclose(file_);
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line without its end of line; false at the end of the file.
  bool next(std::string& line) {
    line.clear();
    for (;;) {
      if (pos_ == len_) {
        const int got = gzread(file_, buf_.data(), static_cast<unsigned>(buf_.size()));
        if (got < 0) {
          int code = 0;
          const char* msg = gzerror(file_, &code);
          throw bad_input(std::string("cannot read (corrupt gzip?): ") + (msg ? msg : "?"), {.file = path_});
        }
        if (got == 0) {
          if (gzeof(file_) == 0) throw bad_input("cannot read", {.file = path_});
          return !line.empty();
        }
        pos_ = 0;
        len_ = static_cast<std::size_t>(got);
      }
      const char* start = buf_.data() + pos_;
      const void* nl = std::memchr(start, '\n', len_ - pos_);
      if (nl) {
        const std::size_t n = static_cast<const char*>(nl) - start;
        line.append(start, n);
        pos_ += n + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return true;
      }
      line.append(start, len_ - pos_);
      pos_ = len_;
    }
  }

 private:
  std::string path_;
  gzFile file_ = nullptr;
  std::array<char, 1 << 16> buf_{};
  std::size_t pos_ = 0, len_ = 0;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '"')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '"')) s.remove_suffix(1);
  return s;
}

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) return;
    start = comma + 1;
  }
}

}  // namespace

UjiDataset read_ujiindoorloc(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw bad_input("no such UJIIndoorLoc file", {.file = path});
  LineReader reader(path);
  UjiDataset d;
  d.path = path;
  std::string line;
  std::vector<std::string_view> fields;
  if (!reader.next(line)) throw bad_input("empty file: expected the UJIIndoorLoc header line", {.file = path, .line = 1});
  split(line, fields);
  std::vector<std::size_t> wap_col;
  std::array<int, kTrailing.size()> role{};
  role.fill(-1);
  for (std::size_t c = 0; c < fields.size(); ++c) {
    if (fields[c].starts_with("WAP")) {
      wap_col.push_back(c);
      d.access_points.emplace_back(fields[c]);
      continue;
    }
    bool known = false;
    for (std::size_t r = 0; r < kTrailing.size(); ++r)
      if (fields[c] == kTrailing[r]) {
        if (role[r] >= 0)
          throw bad_input("header names column " + std::string(kTrailing[r]) + " twice", {.file = path, .line = 1});
        role[r] = static_cast<int>(c);
        known = true;
      }
    if (!known)
      throw bad_input("header column " + std::to_string(c + 1) + " '" + std::string(fields[c]) +
                          "' is neither WAPnnn nor a UJIIndoorLoc column",
                      {.file = path, .line = 1});
  }
  for (std::size_t r = 0; r < kTrailing.size(); ++r)
    if (role[r] < 0)
      throw bad_input(std::string("header has no ") + kTrailing[r] + " column (not a UJIIndoorLoc file?)",
                      {.file = path, .line = 1});
  if (wap_col.empty()) throw bad_input("header has no WAPnnn column", {.file = path, .line = 1});
  const std::size_t columns = fields.size();
  const std::size_t aps = wap_col.size();
  const std::vector<std::string> names(fields.begin(), fields.end());
  d.fingerprints.access_points = aps;

  std::int64_t line_no = 1;
  std::vector<float> row(aps);
  while (reader.next(line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    split(line, fields);
    if (fields.size() != columns)
      throw bad_input("expected " + std::to_string(columns) + " columns, found " + std::to_string(fields.size()),
                      {.file = path, .line = line_no});
    auto fail = [&](std::size_t c, const std::string& why) {
      return bad_input("column " + std::to_string(c + 1) + " (" + names[c] + "): " + why,
                       {.file = path, .line = line_no});
    };
    auto number = [&](std::size_t c) {
      double v = 0;
      const std::string_view f = fields[c];
      const char* end = f.data() + f.size();
      auto [p, err] = std::from_chars(f.data(), end, v);
      if (f.empty() || err != std::errc() || p != end || !std::isfinite(v))
        throw fail(c, "'" + std::string(f) + "' is not a number");
      return v;
    };
    auto integer = [&](std::size_t r) {
      const std::size_t c = static_cast<std::size_t>(role[r]);
      const double v = number(c);
      if (v != std::floor(v) || std::abs(v) > 9e15) throw fail(c, "'" + std::string(fields[c]) + "' is not an integer");
      return static_cast<std::int64_t>(v);
    };
    for (std::size_t a = 0; a < aps; ++a) {
      const double v = number(wap_col[a]);
      // RSSI is <= 0 dBm; the format writes +100 for "not detected".
      if (v > 0 && v != 100) throw fail(wap_col[a], "RSSI " + std::string(fields[wap_col[a]]) + " is neither <= 0 dBm nor 100");
      row[a] = static_cast<float>(v);
    }
    const double lon = number(static_cast<std::size_t>(role[0])), lat = number(static_cast<std::size_t>(role[1]));
    d.fingerprints.add(row, -1, lon, lat);
    d.floor.push_back(static_cast<int>(integer(2)));
    d.building.push_back(static_cast<int>(integer(3)));
    d.space.push_back(static_cast<int>(integer(4)));
    d.relative_position.push_back(static_cast<int>(integer(5)));
    d.user.push_back(static_cast<int>(integer(6)));
    d.phone.push_back(static_cast<int>(integer(7)));
    d.timestamp.push_back(integer(8));
  }
  if (d.size() == 0) throw bad_input("no data rows after the header", {.file = path});
  return d;
}

}  // namespace vantage::localization
