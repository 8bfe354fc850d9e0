// `vantage batch --incremental` (batch_parts.hpp): what the last run in OUTDIR computed,
// read back from its batch.json, so that only the pairs with a new scan are registered.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <fstream>
#include <sstream>

#include "batch_parts.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/json_limits.hpp"

namespace vantage::jobs::batch {

namespace {

using nlohmann::json;

registration::IcpStatus status_of(const std::string& s, const std::string& path) {
  for (auto st : {registration::IcpStatus::failed, registration::IcpStatus::converged,
                  registration::IcpStatus::max_iterations, registration::IcpStatus::too_little_overlap})
    if (s == registration::to_string(st)) return st;
  throw bad_input("batch.json: unknown ICP status '" + s + "'", {.file = path});
}

template <std::size_t N>
std::array<double, N> numbers(const json& j, const char* key, const std::string& path) {
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != N)
    throw bad_input(std::string("batch.json: '") + key + "' must hold " + std::to_string(N) + " numbers", {.file = path});
  std::array<double, N> out{};
  for (std::size_t k = 0; k < N; ++k) out[k] = v.at(k).get<double>();
  return out;
}

}  // namespace

std::int64_t whole(const json& j, std::int64_t lo, std::int64_t hi, const char* what, const std::string& path) {
  const bool ok = j.is_number_integer() && !(j.is_number_unsigned() && j.get<std::uint64_t>() > INT64_MAX) &&
                  j.get<std::int64_t>() >= lo && j.get<std::int64_t>() <= hi;
  if (!ok)
    throw bad_input(std::string(what) + " must be a whole number from " + std::to_string(lo) + " to " +
                        std::to_string(hi) + ", not " + j.dump(),
                    {.file = path});
  return j.get<std::int64_t>();
}

json config_key(const registration::BatchConfig& c, double mesh_voxel, double grid_voxel, double cloud_voxel) {
  json levels = json::array();
  for (const auto& l : c.icp.levels) levels.push_back({l.voxel_size, l.max_distance, l.max_iterations});
  const auto& i = c.icp;
  const auto& g = c.graph;
  return {{"max_pair_distance_m", c.max_pair_distance},
          {"neighbors", c.max_neighbors},
          {"prior_gate", c.prior_gate},
          {"submap_neighbors", c.submap_neighbors},
          {"icp",
           {{"levels", levels}, {"normal_neighbors", i.normal_neighbors}, {"normal_min_spread", i.normal_min_spread},
            {"kernel", registration::to_string(i.kernel)}, {"kernel_scale", i.kernel_scale},
            {"translation_epsilon", i.translation_epsilon}, {"rotation_epsilon", i.rotation_epsilon},
            {"error_epsilon", i.error_epsilon}, {"min_overlap", i.min_inlier_fraction}, {"min_inliers", i.min_inliers},
            {"degeneracy_ratio", i.degeneracy_ratio}, {"information_ratio", i.information_ratio},
            {"information_sigma_floor", i.information_sigma_floor}}},
          {"graph",
           {{"loss", registration::to_string(g.loss)}, {"loss_scale", g.loss_scale},
            {"edge_translation_floor", g.edge_translation_floor}, {"edge_rotation_floor", g.edge_rotation_floor},
            {"use_priors", g.use_priors}, {"default_translation_sigma", g.default_translation_sigma},
            {"default_rotation_sigma", g.default_rotation_sigma}, {"max_iterations", g.max_iterations}}},
          {"mesh_voxel_m", mesh_voxel},
          {"grid_voxel_m", grid_voxel},
          {"cloud_voxel_m", cloud_voxel}};
}

std::optional<Earlier> read_earlier(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  Earlier e;
  const std::string text = ss.str();
  check_json_depth(text, path);
  try {
    const json j = json::parse(text);
    e.config = j.at("config");
    for (const auto& s : j.at("scan_results"))
      e.initial[whole(s.at("id"), 1, INT64_MAX, "a scan's id", path)] = numbers<16>(s, "T_world_scan_initial", path);
    for (const auto& l : j.at("links")) {
      if (l.contains("submap_scans")) continue;  // the submap pass runs again
      registration::PairResult p;
      auto& r = p.icp;
      r.status = status_of(l.at("icp_status").get<std::string>(), path);
      r.converged = r.status == registration::IcpStatus::converged;
      r.inlier_fraction = l.at("overlap").get<double>();
      r.rmse = l.at("rmse_m").get<double>();
      r.inliers = static_cast<std::size_t>(whole(l.at("inliers"), 0, INT64_MAX, "a link's inliers", path));
      r.iterations = static_cast<int>(whole(l.at("iterations"), 0, INT32_MAX, "a link's iterations", path));
      r.message = l.at("message").get<std::string>();
      if (r.converged) {
        r.T_target_source = pose_from_row_major(numbers<16>(l, "T_target_source", path));
        const auto info = numbers<36>(l, "information", path);
        for (int a = 0; a < 6; ++a)
          for (int b = 0; b < 6; ++b) r.information(a, b) = info[static_cast<std::size_t>(6 * a + b)];
      }
      e.links[{whole(l.at("target"), 1, INT64_MAX, "a link's target", path),
               whole(l.at("source"), 1, INT64_MAX, "a link's source", path)}] = std::move(p);
    }
  } catch (const json::exception& x) {
    throw bad_input(std::string("the last run's batch.json cannot be read back (") + x.what() +
                        "); run without --incremental",
                    {.file = path});
  }
  return e;
}

}  // namespace vantage::jobs::batch
