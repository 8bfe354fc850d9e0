// The mission's facade coverage ceiling and its per-site cache (mission_ceiling.hpp).
#include "mission_ceiling.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mission_model.hpp"
#include "vantage/hw/facade_ceiling.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::jobs::mission {

using nlohmann::json;

namespace {

constexpr int kCacheVersion = 1;

/// FNV-1a, 64 bits: the cache's key, not a security measure.
struct Hash {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  void text(const std::string& s) {
    value(s.size());
    bytes(s.data(), s.size());
  }
};

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string pack_bits(const std::vector<std::uint8_t>& bits) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < bits.size(); i += 4) {
    int nibble = 0;
    for (std::size_t k = 0; k < 4 && i + k < bits.size(); ++k) nibble |= (bits[i + k] ? 1 : 0) << k;
    out.push_back(digits[nibble]);
  }
  return out;
}

bool unpack_bits(const std::string& text, std::size_t n, std::vector<std::uint8_t>& bits) {
  if (text.size() != (n + 3) / 4) return false;
  bits.assign(n, 0);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const int nibble = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (nibble < 0) return false;
    for (std::size_t k = 0; k < 4 && 4 * i + k < n; ++k) bits[4 * i + k] = (nibble >> k) & 1;
  }
  return true;
}

hw::CeilingConfig ceiling_config(const Context& ctx) {
  hw::CeilingConfig cfg;
  const hw::SimConfig sim = ctx.robot ? ctx.robot_cfg : hw::SimConfig{};
  cfg.scanner_height = sim.scanner_height;
  cfg.body_radius = sim.robot_radius;
  return cfg;
}

std::uint64_t cache_key(const Context& ctx, const hw::CeilingConfig& cfg, double clearance, std::uint32_t component,
                        std::size_t patches) {
  Hash h;
  h.value(kCacheVersion);
  const hw::SceneMesh& m = ctx.scene->mesh();
  h.value(m.vertices.size());
  for (const auto& v : m.vertices) h.bytes(v.data(), 3 * sizeof(float));
  h.value(m.triangles.size());
  for (const auto& t : m.triangles) h.bytes(t.data(), 3 * sizeof(int));
  for (std::uint32_t o : m.triangle_object) h.value(o);
  for (const auto& o : m.objects) h.text(o.kind);
  h.value(m.terrain.amplitude);
  h.value(m.terrain.wavelength);
  for (int k = 0; k < 4; ++k) h.value(m.terrain.phase[k]), h.value(m.terrain.angle[k]);
  for (const MapFeature& f : ctx.site.map.features) {
    h.value(static_cast<int>(f.kind));
    for (const Point2& p : f.polygon.outer) h.value(p.x()), h.value(p.y());
    for (const Ring2& r : f.polygon.holes)
      for (const Point2& p : r) h.value(p.x()), h.value(p.y());
  }
  h.value(clearance);
  h.value(component);
  const hw::ScanSettings& s = ctx.request.scan;
  for (double v : {s.min_range, s.max_range, s.v_min, s.v_max, s.max_grazing}) h.value(v);
  for (double v : {cfg.spacing, cfg.converged, cfg.scanner_height, cfg.body_height, cfg.body_radius, cfg.sample_offset})
    h.value(v);
  h.value(cfg.max_halvings);
  h.value(patches);
  return h.h;
}

json levels_json(const hw::CeilingResult& r) {
  json out = json::array();
  for (const auto& l : r.levels)
    out.push_back({{"spacing_m", l.spacing}, {"positions", l.positions}, {"ceiling", l.ceiling}, {"rays", l.rays},
                   {"time_s", l.time_s}});
  return out;
}

}  // namespace

std::filesystem::path ceiling_cache_dir(const std::string& requested) {
  if (!requested.empty()) return requested;
  if (const char* v = std::getenv("VANTAGE_CACHE_DIR"); v && *v) return v;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "vantage";
  if (const char* home = std::getenv("HOME"); home && *home) return std::filesystem::path(home) / ".cache" / "vantage";
  return {};
}

SiteCeiling site_ceiling(Context& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  const double clearance = (ctx.robot ? ctx.robot_cfg : hw::SimConfig{}).drive_clearance();
  // The site as mapped, without the obstacles the mission put down: from the start.
  const planning::Roadmap roadmap = planning::Roadmap::build(ctx.site.map, {.robot_radius = clearance});
  std::uint32_t component = roadmap.main_component();
  if (!ctx.state.tour.empty()) {
    try {
      const auto at = roadmap.attach("start", ctx.state.tour.front());
      if (at.vertex != planning::Roadmap::kNoVertex) component = roadmap.components()[at.vertex];
    } catch (const Error&) {
      // a start the roadmap does not reach: the main component
    }
  }
  // The component by its lowest vertex, so that starts in the same one share the cache.
  std::uint32_t representative = component;
  for (std::uint32_t v = 0; v < roadmap.components().size(); ++v)
    if (roadmap.components()[v] == component) {
      representative = v;
      break;
    }
  const auto& patches = ctx.model->facade_coverage().patches();
  const hw::CeilingConfig cfg = ceiling_config(ctx);
  const std::string key = hex(cache_key(ctx, cfg, clearance, representative, patches.size()));
  const std::filesystem::path dir = ceiling_cache_dir(ctx.request.cache_dir);
  const std::filesystem::path file = dir.empty() ? std::filesystem::path() : dir / ("ceiling-" + key + ".json");
  SiteCeiling out;
  if (!file.empty()) {
    try {
      std::ifstream in(file);
      json cached = in ? json::parse(in, nullptr, /*allow_exceptions=*/false) : json();
      if (cached.is_object() && cached.value("key", "") == key && cached.value("version", 0) == kCacheVersion &&
          unpack_bits(cached.value("capturable", ""), patches.size(), out.capturable) &&
          cached.at("method").is_object()) {
        out.ceiling = cached.at("ceiling").get<double>();
        out.info = cached.at("method");
        out.info["cached"] = file.string();
        return out;
      }
    } catch (const json::exception&) {
      // a cache of the wrong shape is recomputed (and rewritten) like a missing one
    }
    out = {};
  }
  Eigen::AlignedBox2d bounds;
  for (const MapFeature& f : ctx.site.map.features)
    for (const Point2& p : f.polygon.outer) bounds.extend(p);
  hw::CeilingResult r;
  ctx.engine.execute([&] {
    r = hw::facade_ceiling(*ctx.scene, patches, bounds, [&](double x, double y) {
      return roadmap.reaches(Point2(x, y), component);
    }, ctx.request.scan, cfg);
  });
  out.ceiling = r.ceiling;
  out.capturable = std::move(r.capturable);
  out.info = {{"method", "dense reachable scanner positions, halved until converged (hw/facade_ceiling.hpp)"},
              {"spacing_m", r.levels.empty() ? 0.0 : r.levels.back().spacing},
              {"positions", r.levels.empty() ? 0 : r.levels.back().positions},
              {"converged", r.converged},
              {"converge_tolerance", cfg.converged},
              {"levels", levels_json(r)},
              {"capturable_area_m2", r.capturable_area},
              {"time_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  if (!file.empty()) {
    try {
      std::filesystem::create_directories(dir);
      const json cached = {{"version", kCacheVersion}, {"key", key}, {"site", ctx.request.site},
                           {"ceiling", out.ceiling}, {"method", out.info}, {"capturable", pack_bits(out.capturable)}};
      write_file_atomically(file.string(), cached.dump() + "\n");
    } catch (const std::exception&) {
      // a cache that cannot be written costs the next run the time, nothing else
    }
  }
  out.info["cached"] = nullptr;
  return out;
}

}  // namespace vantage::jobs::mission
