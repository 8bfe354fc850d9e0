#include "mission_curve.hpp"

namespace vantage::jobs::mission {

using nlohmann::json;

namespace {

json point(int views, int stage, double coverage, double distance, double ceiling) {
  json p = {{"views", views}, {"coverage", coverage}, {"distance_m", distance}};
  if (stage > 0) p["stage"] = stage;
  p["of_ceiling"] = ceiling > 0 ? json(coverage / ceiling) : json(nullptr);
  return p;
}

}  // namespace

json coverage_curve(const std::vector<ViewRecord>& views, double ceiling) {
  json out = json::array();
  double distance = 0, before = 0;
  int n = 0;
  for (const ViewRecord& v : views) {
    distance += v.distance_m;
    if (v.status != "scanned") continue;
    json p = point(++n, v.stage, v.coverage_after, distance, ceiling);
    p["added"] = v.coverage_after - before;
    before = v.coverage_after;
    if (v.nbv.is_object() && v.nbv.contains("gain")) p["predicted_gain"] = v.nbv["gain"];
    out.push_back(p);
  }
  return out;
}

json curve_of(const std::vector<double>& coverage, const std::vector<double>& distance_m, double ceiling) {
  json out = json::array();
  for (std::size_t i = 0; i < coverage.size(); ++i)
    out.push_back(point(static_cast<int>(i + 1), 0, coverage[i], i < distance_m.size() ? distance_m[i] : 0.0, ceiling));
  return out;
}

json views_to(const json& curve, double ceiling) {
  json out = json::object();
  for (int target : {90, 95, 98, 99}) {
    json n = nullptr;
    if (ceiling > 0 && curve.is_array())
      for (const json& p : curve)
        if (p.value("coverage", 0.0) >= target / 100.0 * ceiling) {
          n = p.at("views");
          break;
        }
    out[std::to_string(target)] = n;
  }
  return out;
}

}  // namespace vantage::jobs::mission
