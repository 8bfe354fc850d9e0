#pragma once
// Small UJIIndoorLoc-format files for the WiFi tests: `aps` WAP columns, then the nine
// columns of the format (wifi_ujiindoorloc.hpp).
#include <zlib.h>

#include <string>
#include <vector>

namespace vantage::test {

struct UjiRow {
  std::vector<double> rssi;  ///< one per WAP, 100 = not detected
  double lon = 0, lat = 0;
  int floor = 0, building = 0, space = 1, relpos = 2, user = 1, phone = 1;
  long long timestamp = 1371713733;
};

inline std::string uji_header(std::size_t aps) {
  std::string s;
  for (std::size_t a = 1; a <= aps; ++a) {
    char name[16];
    std::snprintf(name, sizeof name, "WAP%03zu,", a);
    s += name;
  }
  s += "LONGITUDE,LATITUDE,FLOOR,BUILDINGID,SPACEID,RELATIVEPOSITION,USERID,PHONEID,TIMESTAMP\n";
  return s;
}

inline std::string uji_line(const UjiRow& r) {
  std::string s;
  auto num = [&s](double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g,", v);
    s += buf;
  };
  for (double v : r.rssi) num(v);
  num(r.lon);
  num(r.lat);
  for (long long v : {(long long)r.floor, (long long)r.building, (long long)r.space, (long long)r.relpos,
                      (long long)r.user, (long long)r.phone})
    s += std::to_string(v) + ",";
  s += std::to_string(r.timestamp) + "\n";
  return s;
}

inline std::string uji_text(const std::vector<UjiRow>& rows) {
  std::string s = uji_header(rows.empty() ? 3 : rows.front().rssi.size());
  for (const UjiRow& r : rows) s += uji_line(r);
  return s;
}

inline void write_gz(const std::string& path, const std::string& text) {
  gzFile f = gzopen(path.c_str(), "wb");
  gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
  gzclose(f);
}

/// Two buildings, two floors each, four access points per floor heard strongly there
/// and weakly on the floor above; two phones, a few positions per floor.
inline std::vector<UjiRow> uji_toy_rows() {
  std::vector<UjiRow> rows;
  for (int b = 0; b < 2; ++b)
    for (int f = 0; f < 2; ++f)
      for (int phone = 1; phone <= 2; ++phone)
        for (int i = 0; i < 3; ++i) {
          UjiRow r;
          r.rssi.assign(16, 100);
          const int base = (b * 2 + f) * 4;
          for (int a = 0; a < 4; ++a) r.rssi[base + a] = -40 - 10 * a - 3 * i - (phone == 2 ? 4 : 0);
          if (f == 0) r.rssi[base + 4] = -95;
          r.lon = -7600 + 100 * b + 5 * i;
          r.lat = 4864800 + 3 * i;
          r.floor = f;
          r.building = b;
          r.phone = phone;
          r.user = phone + 10;
          rows.push_back(r);
        }
  return rows;
}

}  // namespace vantage::test
