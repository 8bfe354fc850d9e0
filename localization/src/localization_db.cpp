// Reading and writing the topological localization database (format in
// localization_db.hpp).
#include "vantage/localization/localization_db.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::localization {

namespace {

constexpr const char* kMagic = "vantage-localization-db";
constexpr int kVersion = 1;

template <class T>
void put(std::ostream& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.write(bytes, sizeof(T));
}

template <class T>
T get(const char*& p) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  p += sizeof(T);
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

std::size_t record_size(const LocalizationDb& db) {
  return 4 + 3 * 8 + 4 * db.access_points.size() + static_cast<std::size_t>(db.image_width) * db.image_height * 3;
}

void check_name(const std::string& name, const std::string& what, const std::string& source) {
  if (name.empty() || name.find_first_of("\r\n") != std::string::npos)
    throw bad_input(what + " '" + name + "' is empty or contains a line break", {.file = source});
}

}  // namespace

void LocalizationDb::validate(const std::string& source) const {
  const ErrorLocation at{.file = source};
  if (image_width <= 0 || image_height <= 0) throw bad_input("localization db: image size must be positive", at);
  if (regions.empty()) throw bad_input("localization db: no regions", at);
  for (const auto& r : regions) check_name(r, "region name", source);
  for (const auto& a : access_points) check_name(a, "access point id", source);
  if (!(time_of_day >= 0 && time_of_day <= 24) || !(overcast >= 0 && overcast <= 1))
    throw bad_input("localization db: lighting out of range (time of day 0-24 h, overcast 0-1)", at);
  const std::size_t pixels = static_cast<std::size_t>(image_width) * image_height * 3;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const DbSample& s = samples[i];
    const std::string which = "localization db sample " + std::to_string(i) + ": ";
    if (s.region < 0 || s.region >= static_cast<int>(regions.size()))
      throw bad_input(which + "region index " + std::to_string(s.region) + " out of range", at);
    if (s.rssi.size() != access_points.size())
      throw bad_input(which + std::to_string(s.rssi.size()) + " RSSI values for " +
                          std::to_string(access_points.size()) + " access points", at);
    if (s.image.size() != pixels) throw bad_input(which + "image has a wrong pixel count", at);
    if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.heading))
      throw bad_input(which + "pose is not finite", at);
  }
}

void write_localization_db(const std::string& path, const LocalizationDb& db) {
  db.validate(path);
  write_file_atomically(path, [&](std::ostream& out) {
    std::ostringstream h;
    h.precision(17);
    h << kMagic << ' ' << kVersion << '\n'
      << "site " << db.site << '\n'
      << "image " << db.image_width << ' ' << db.image_height << '\n'
      << "lighting " << db.time_of_day << ' ' << db.overcast << '\n'
      << "seed " << db.seed << '\n'
      << "spacing " << db.spacing << '\n'
      << "regions " << db.regions.size() << '\n';
    for (const auto& r : db.regions) h << r << '\n';
    h << "access_points " << db.access_points.size() << '\n';
    for (const auto& a : db.access_points) h << a << '\n';
    h << "samples " << db.samples.size() << '\n' << "data\n";
    out << h.str();
    for (const DbSample& s : db.samples) {
      put<std::int32_t>(out, s.region);
      put<double>(out, s.x);
      put<double>(out, s.y);
      put<double>(out, s.heading);
      for (float v : s.rssi) put<float>(out, v);
      out.write(reinterpret_cast<const char*>(s.image.data()), static_cast<std::streamsize>(s.image.size()));
    }
  });
}

LocalizationDb read_localization_db(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw bad_input("no such localization database", {.file = path});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input("cannot open the localization database", {.file = path});
  std::string bytes(static_cast<std::size_t>(std::filesystem::file_size(path, ec)), '\0');
  if (ec || !in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())))
    throw bad_input("cannot read the localization database", {.file = path});
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  const auto line = [&]() -> std::string {
    ++line_no;
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end - pos > 4096)
      throw bad_input("not a localization database (header ends early)", {.file = path, .line = line_no});
    std::string l = bytes.substr(pos, end - pos);
    pos = end + 1;
    return l;
  };
  const auto fail = [&](const std::string& what) {
    return bad_input("localization database header: " + what, {.file = path, .line = line_no});
  };
  // "key value..." with the given key; returns the rest.
  const auto field = [&](const char* key) {
    const std::string l = line();
    const std::string k = std::string(key) + ' ';
    if (l.rfind(k, 0) != 0) throw fail(std::string("expected '") + key + " ...'");
    return l.substr(k.size());
  };
  const std::string first = line();
  if (first.rfind(kMagic, 0) != 0) throw bad_input("not a localization database (no 'vantage-localization-db' line)", {.file = path, .line = 1});
  if (first != std::string(kMagic) + ' ' + std::to_string(kVersion))
    throw bad_input("unsupported localization database version: '" + first + "'", {.file = path, .line = 1});
  LocalizationDb db;
  const auto numbers = [&](const std::string& text, auto&... out) {
    std::istringstream s(text);
    ((s >> out), ...);
    std::string rest;
    if (!s || (s >> rest)) throw fail("bad numbers '" + text + "'");
  };
  db.site = field("site");
  numbers(field("image"), db.image_width, db.image_height);
  numbers(field("lighting"), db.time_of_day, db.overcast);
  numbers(field("seed"), db.seed);
  numbers(field("spacing"), db.spacing);
  std::size_t count = 0;
  numbers(field("regions"), count);
  if (count > 100000) throw fail("too many regions");
  for (std::size_t i = 0; i < count; ++i) db.regions.push_back(line());
  numbers(field("access_points"), count);
  if (count > 100000) throw fail("too many access points");
  for (std::size_t i = 0; i < count; ++i) db.access_points.push_back(line());
  std::size_t samples = 0;
  numbers(field("samples"), samples);
  if (line() != "data") throw fail("expected 'data'");
  if (db.image_width <= 0 || db.image_height <= 0 || db.image_width > 100000 || db.image_height > 100000)
    throw fail("image size out of range");
  const std::size_t rec = record_size(db);
  if (samples > (bytes.size() - pos) / rec || (bytes.size() - pos) != samples * rec)
    throw bad_input("localization database is truncated or damaged: " + std::to_string(bytes.size() - pos) +
                        " data bytes, expected " + std::to_string(samples) + " records of " + std::to_string(rec),
                    {.file = path});
  const char* p = bytes.data() + pos;
  const std::size_t pixels = static_cast<std::size_t>(db.image_width) * db.image_height * 3;
  db.samples.resize(samples);
  for (DbSample& s : db.samples) {
    s.region = get<std::int32_t>(p);
    s.x = get<double>(p);
    s.y = get<double>(p);
    s.heading = get<double>(p);
    s.rssi.resize(db.access_points.size());
    for (float& v : s.rssi) v = get<float>(p);
    s.image.assign(reinterpret_cast<const std::uint8_t*>(p), reinterpret_cast<const std::uint8_t*>(p) + pixels);
    p += pixels;
  }
  db.validate(path);
  return db;
}

}  // namespace vantage::localization
