// MissionConfig: one table of fields (group, key, unit, range, meaning) drives reading,
// writing, validation, differences and the documentation, so that they cannot disagree.
#include "vantage/jobs/mission_config.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>
#include <variant>

#include "vantage/engine/error.hpp"

namespace vantage::jobs {

namespace {

using nlohmann::json;

struct Field {
  const char* group;
  const char* key;
  std::variant<double*, int*, bool*> value;
  double lo, hi;  ///< inclusive range of numbers (ignored for booleans)
  const char* unit;
  const char* meaning;
};

/// The fields of `c`, in file order. Works for a const config through const_cast: the
/// readers only read.
std::vector<Field> fields(MissionConfig& c) {
  auto& s1 = c.stage1;
  auto& s2 = c.stage2;
  auto& o = c.obstacles;
  auto& m = c.model;
  return {
      {"stage1", "planner_range_m", &s1.planner_range_m, 1, 1000, "m", "views are planned for what lies this near"},
      {"stage1", "seed_planner_range_m", &s1.seed_planner_range_m, 1, 1000, "m", "the seed's method (--method seed, the baseline) plans for what lies this near"},
      {"stage1", "seed_samples", &s1.seed_samples, 1, 1e6, "", "the seed's method (--method seed, the baseline) draws this many candidates (the seed's 1000)"},
      {"stage1", "smallest_cover", &s1.smallest_cover, 0, 0, "", "after the greedy cover, the fewest views found that image the same boundary (not for the seed's method)"},
      {"stage2", "nbv_range_m", &s2.nbv_range_m, 1, 1000, "m", "the tally counts targets this near a candidate"},
      {"stage2", "candidate_spacing_m", &s2.candidate_spacing_m, 0.1, 100, "m", "between candidate positions"},
      {"stage2", "travel_weight", &s2.travel_weight, 0, 100, "", "score penalty per site diagonal driven, as a share of the best gain"},
      {"stage2", "max_grazing_deg", &s2.max_grazing_deg, 1, 90, "deg", "rays beyond this angle from a target's normal do not count"},
      {"stage2", "field_of_view", &s2.field_of_view, 0, 0, "", "the scanner's vertical field of view limits what a candidate sees"},
      {"stage2", "map_prior", &s2.map_prior, 0, 0, "", "unseen space outside the map's buildings counts as air: the frontier is the unseen facade"},
      {"stage2", "facade_prior", &s2.facade_prior, 0, 0, "", "targets near a wall of the 2-D map count 1, others off_facade_weight"},
      {"stage2", "off_facade_weight", &s2.off_facade_weight, 0, 1, "", "the weight of a target away from every mapped wall"},
      {"stage2", "facade_margin_m", &s2.facade_margin_m, 0, 20, "m", "a target this near a mapped wall is near it"},
      {"stage2", "min_gain_m2", &s2.min_gain_m2, 0, 1e9, "m^2", "stage 2 stops when the best view resolves less frontier"},
      {"stage2", "max_unscanned_in_row", &s2.max_unscanned_in_row, 1, 1e6, "views", "stage 2 stops after this many views in a row not scanned"},
      {"stage2", "stall_views", &s2.stall_views, 0, 1e6, "views", "stage 2 stops when these last scans grew the seen facade by less than stall_gain (0: off)"},
      {"stage2", "stall_gain", &s2.stall_gain, 0, 1, "", "a fraction of the seen facade (occupied voxels within facade_margin_m of a mapped wall)"},
      {"stage2", "link_views", &s2.link_views, 0, 0, "", "a scan the robot did not register and no pair of the final graph accepts gets one view towards the nearest registered scan (mission_link.hpp)"},
      {"stage2", "link_min_apart_m", &s2.link_min_apart_m, 0, 1000, "m", "no link view for a scan this near a registered one"},
      {"stage2", "link_reach_m", &s2.link_reach_m, 1, 1000, "m", "a link view stands at most this far along the roadmap from its scan"},
      {"obstacles", "max_replans", &o.max_replans, 0, 100, "", "replans per view before it is skipped"},
      {"obstacles", "back_off_m", &o.back_off_m, 0, 10, "m", "the robot backs away this far from what blocked it"},
      {"obstacles", "max_obstacles", &o.max_obstacles, 0, 10000, "", "obstacles put on the map at most"},
      {"obstacles", "sense_range_m", &o.sense_range_m, 1, 100, "m", "the look at what blocked reaches this far"},
      {"obstacles", "link_distance_m", &o.link_distance_m, 0.05, 10, "m", "returns closer than this are one object"},
      {"obstacles", "map_margin_m", &o.map_margin_m, 0, 10, "m", "returns this near the map's walls are the map's own"},
      {"obstacles", "fallback_half_m", &o.fallback_half_m, 0.1, 20, "m", "half the side of the square put down when the look sees nothing"},
      {"obstacles", "max_reach_m", &o.max_reach_m, 0.5, 100, "m", "a footprint holds returns this near the point that blocked"},
      {"model", "registration_cell_m", &m.registration_cell_m, 0.01, 10, "m", "thinning of the model scans register against"},
      {"model", "mesh_voxel_m", &m.mesh_voxel_m, 0.02, 10, "m", "the merged mesh's TSDF voxel"},
  };
}

std::vector<Field> fields(const MissionConfig& c) { return fields(const_cast<MissionConfig&>(c)); }

std::string name(const Field& f) { return std::string(f.group) + "." + f.key; }

json value_of(const Field& f) {
  return std::visit([](auto* p) { return json(*p); }, f.value);
}

std::string range_text(const Field& f) {
  std::ostringstream s;
  s << f.lo << ".." << f.hi;
  return s.str();
}

}  // namespace

void MissionConfig::validate() const {
  for (const Field& f : fields(*this)) {
    if (std::holds_alternative<bool*>(f.value)) continue;
    const double v = std::holds_alternative<double*>(f.value) ? *std::get<double*>(f.value)
                                                               : *std::get<int*>(f.value);
    if (!(v >= f.lo && v <= f.hi))
      throw bad_input("mission config: " + name(f) + " must be in " + range_text(f) + (*f.unit ? " " : "") + f.unit);
  }
}

std::string MissionConfig::to_json_text() const {
  json out = json::object();
  for (const Field& f : fields(*this)) out[f.group][f.key] = value_of(f);
  return out.dump(2);
}

void MissionConfig::merge_json_text(const std::string& text, const std::string& source) {
  const ErrorLocation where{.file = source};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw bad_input(std::string("mission config is not JSON: ") + e.what(), where);
  }
  if (!j.is_object()) throw bad_input("mission config must be a JSON object of groups", where);
  MissionConfig next = *this;  // all or nothing: a bad key leaves *this as it was
  std::vector<Field> all = fields(next);
  for (const auto& [group, keys] : j.items()) {
    bool known_group = false;
    for (const Field& f : all) known_group = known_group || group == f.group;
    if (!known_group) throw bad_input("mission config: unknown group '" + group + "'", where);
    if (!keys.is_object()) throw bad_input("mission config: " + group + " must be an object of keys", where);
    for (const auto& [key, value] : keys.items()) {
      Field* hit = nullptr;
      for (Field& f : all)
        if (group == f.group && key == f.key) hit = &f;
      if (!hit) throw bad_input("mission config: unknown key '" + group + "." + key + "'", where);
      const std::string n = name(*hit);
      if (auto* b = std::get_if<bool*>(&hit->value)) {
        if (!value.is_boolean()) throw bad_input("mission config: " + n + " must be true or false", where);
        **b = value.get<bool>();
        continue;
      }
      if (!value.is_number()) throw bad_input("mission config: " + n + " must be a number", where);
      const double v = value.get<double>();
      if (!(v >= hit->lo && v <= hit->hi))
        throw bad_input("mission config: " + n + " must be in " + range_text(*hit) + (*hit->unit ? " " : "") +
                            hit->unit + ", got " + value.dump(),
                        where);
      if (auto* d = std::get_if<double*>(&hit->value)) {
        **d = v;
      } else {
        if (v != std::floor(v)) throw bad_input("mission config: " + n + " must be a whole number, got " + value.dump(), where);
        *std::get<int*>(hit->value) = static_cast<int>(v);
      }
    }
  }
  *this = next;
}

std::vector<std::string> MissionConfig::differences(const MissionConfig& other) const {
  std::vector<std::string> out;
  const std::vector<Field> a = fields(*this), b = fields(other);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const json va = value_of(a[i]), vb = value_of(b[i]);
    if (va != vb) out.push_back(name(a[i]) + ": " + va.dump() + " -> " + vb.dump());
  }
  return out;
}

std::string MissionConfig::describe() {
  const MissionConfig defaults;
  std::ostringstream s;
  s << "| key | default | unit | range | meaning |\n|---|---|---|---|---|\n";
  for (const Field& f : fields(defaults)) {
    const bool flag = std::holds_alternative<bool*>(f.value);
    s << "| `" << name(f) << "` | " << value_of(f).dump() << " | " << f.unit << " | "
      << (flag ? "true, false" : range_text(f)) << " | " << f.meaning << " |\n";
  }
  return s.str();
}

}  // namespace vantage::jobs
