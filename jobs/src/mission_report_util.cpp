// Summary access, escaping and formatting for the mission report (mission_report_parts.hpp).
#include <cmath>
#include <cstdio>

#include "mission_report_parts.hpp"

namespace vantage::jobs::report {

namespace fs = std::filesystem;

const Json* field(const Json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return nullptr;
  return &*it;
}

const Json* field(const Json* j, const char* key) { return j ? field(*j, key) : nullptr; }

std::optional<double> number(const Json* j, const char* key) {
  const Json* v = field(j, key);
  if (!v || !v->is_number()) return std::nullopt;
  const double d = v->get<double>();
  if (!std::isfinite(d)) return std::nullopt;
  return d;
}

std::string text(const Json* j, const char* key) {
  const Json* v = field(j, key);
  if (!v) return {};
  if (v->is_string()) return v->get<std::string>();
  if (v->is_number() || v->is_boolean()) return v->dump();
  return {};
}

std::optional<Point2> point(const Json* j) {
  if (!j || !j->is_array() || j->size() < 2 || !(*j)[0].is_number() || !(*j)[1].is_number())
    return std::nullopt;
  const Point2 p((*j)[0].get<double>(), (*j)[1].get<double>());
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return std::nullopt;
  return p;
}

std::optional<Point2> point(const Json* j, const char* key) { return point(field(j, key)); }

std::string esc(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        // Control characters other than tab/newline are not allowed in HTML text.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') out += ' ';
        else out += c;
    }
  }
  return out;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string grouped(double v, int decimals) {
  const std::string s = fixed(v, decimals);
  const std::size_t sign = s[0] == '-' ? 1 : 0;
  std::size_t end = s.find('.');
  if (end == std::string::npos) end = s.size();
  // Built afresh rather than with insert(): GCC 12 warns falsely (-Wrestrict) on that.
  std::string out(s, 0, sign);
  for (std::size_t i = sign; i < end; ++i) {
    if (i > sign && (end - i) % 3 == 0) out += ',';
    out += s[i];
  }
  out.append(s, end, std::string::npos);
  return out;
}

std::string fmt(std::optional<double> v, int decimals, std::string_view unit) {
  if (!v) return kDash;
  std::string s = grouped(*v, decimals);
  if (!unit.empty()) {
    s += "&#8239;";  // narrow no-break space: a unit never wraps away from its number
    s += unit;
  }
  return s;
}

std::string pct(std::optional<double> share, int decimals) {
  if (!share) return kDash;
  return fmt(*share * 100, decimals, "%");
}

std::string mm(std::optional<double> metres, int decimals) {
  if (!metres) return kDash;
  return fmt(*metres * 1000, decimals, "mm");
}

std::string length(std::optional<double> metres) {
  if (!metres) return kDash;
  const double a = std::abs(*metres);
  if (a >= 1) return fmt(*metres, 2, "m");
  return mm(metres, a >= 0.1 ? 0 : 1);
}

std::string duration(std::optional<double> seconds) {
  if (!seconds) return kDash;
  const double s = *seconds;
  if (s < 60) return fmt(s, s < 10 ? 2 : 1, "s");
  char buf[64];
  const long total = std::lround(s);
  if (total < 3600)
    std::snprintf(buf, sizeof buf, "%ld&#8239;min %02ld&#8239;s", total / 60, total % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld&#8239;h %02ld&#8239;min", total / 3600, (total % 3600) / 60);
  return buf;
}

std::string url(const fs::path& relative) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : relative.generic_string()) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '-' || c == '_' || c == '.' || c == '~' || c == '/';
    if (plain) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  // A leading "name:" would read as a URL scheme; "./" keeps it a path.
  if (out.find(':') != std::string::npos || (!out.empty() && out[0] == '/')) out.insert(0, "./");
  return out;
}

fs::path link(const fs::path& outdir, const fs::path& link_base, const std::string& rel) {
  const fs::path p(rel);
  const fs::path full = (p.is_absolute() ? p : fs::absolute(outdir) / p).lexically_normal();
  const fs::path r = full.lexically_relative(fs::absolute(link_base).lexically_normal());
  return r.empty() ? full : r;
}

std::vector<View> read_views(const Json& summary) {
  std::vector<View> out;
  const Json* views = field(summary, "views");
  if (!views || !views->is_array()) return out;
  for (const Json& j : *views) {
    View v;
    v.number = static_cast<int>(out.size()) + 1;
    v.index = static_cast<int>(number(&j, "index").value_or(v.number - 1));
    v.stage = static_cast<int>(number(&j, "stage").value_or(1));
    v.skipped = text(&j, "status") == "skipped";
    v.truth = point(&j, "position_true");
    v.estimate = point(&j, "position_estimated");
    v.target = point(&j, "target");
    v.json = &j;
    out.push_back(v);
  }
  return out;
}

int view_number(const std::vector<View>& views, const Json* to_view) {
  if (!to_view || !to_view->is_number()) return 0;
  const double i = to_view->get<double>();
  for (const View& v : views)
    if (v.index == i) return v.number;
  return 0;
}

int severity(const View& v) {
  if (v.skipped) return 2;
  // From the status alone: a note explains (an anchor scan, a retry) without flagging.
  const std::string status = text(field(v.json, "registration"), "status");
  if (status.find("fail") != std::string::npos) return 2;
  if (!status.empty() && status != "registered" && status != "anchor" && status != "reference")
    return 1;
  return 0;
}

}  // namespace vantage::jobs::report
