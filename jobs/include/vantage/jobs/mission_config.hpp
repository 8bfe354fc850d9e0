#pragma once
// The mission's constants in one place (issue 15, part 7), each with its unit and
// default: `vantage mission --config FILE.json` overrides any of them, the effective
// configuration goes into summary.json and the checkpoint, and a --resume with a
// different one is refused, naming the difference.
//
// The file is JSON with the groups and keys below, every key optional, e.g.
//   {"stage2": {"candidate_spacing_m": 1.0, "facade_prior": false}}
// An unknown group or key, a value of the wrong type or outside its range is a BadInput
// naming the file and the key. `vantage mission --print-config` prints the defaults
// with their units and meaning (docs/mission-config.md is that output).
#include <string>
#include <vector>

namespace vantage::jobs {

struct MissionConfig {
  /// Stage 1 (seed section 4.1): the initial views from the 2-D map.
  struct Stage1 {
    double planner_range_m = 40;  ///< views are planned for what lies this near
    /// The seed's method (`--method seed`, the baseline of `--compare-baseline`) plans
    /// with its own range, so that Vantage's does not move the baseline.
    double seed_planner_range_m = 40;
    /// And draws its own count of candidates, the seed's 1000, whatever --samples says.
    int seed_samples = 1000;
    /// After the greedy cover, the fewest views found that image the same boundary
    /// (planning::smallest_cover); the seed's method keeps its greedy cover. On by default
    /// since the real crops' seeds 1-3 and the old town's seeds 1-5 ran with it: on the quad
    /// 17.0 % fewer views than the seed's method to its end instead of 12.1 %, 99.67 % of
    /// the ceiling instead of 99.59 %; on the crops as good as the greedy cover
    /// (bench/README.md, sessions 9 and 10).
    bool smallest_cover = true;
  } stage1;

  /// Stage 2 (seed section 5): next-best views from the voxel model.
  struct Stage2 {
    double nbv_range_m = 80;          ///< the tally counts targets this near a candidate (the scan range)
    double candidate_spacing_m = 2;   ///< between candidate positions on the ground grid
    double travel_weight = 0.1;       ///< score penalty per site diagonal driven (share of the best gain)
    double max_grazing_deg = 70;      ///< rays beyond this angle from a target's normal do not count
    /// The scanner's vertical field of view limits which targets a candidate sees (a
    /// facade's top steeply above a near candidate is out of view).
    bool field_of_view = true;
    /// The map prior: unseen space outside the map's buildings and obstacles (above the
    /// ground) is taken as empty air for the decision, so the frontier is the unseen
    /// facade itself and a view across unseen air to a tall facade counts.
    bool map_prior = true;
    /// Targets (frontier voxels) weighted by how likely they are facade: near a wall
    /// of the 2-D map they count 1, elsewhere `off_facade_weight`.
    bool facade_prior = true;
    double off_facade_weight = 0.2;   ///< 0..1: the weight of a target away from every mapped wall
    double facade_margin_m = 1.0;     ///< a target's centre this near a mapped wall is "near"
    /// Stops when the best candidate resolves less than this much frontier (m^2 of
    /// voxel faces, voxel_size^2 each; weighted targets with the facade prior).
    double min_gain_m2 = 10;
    int max_unscanned_in_row = 5;     ///< stops after this many views in a row not scanned
    /// Stops when the last `stall_views` scans together grew the model's seen facade
    /// (occupied voxels within facade_margin_m of a wall of the site's map, above the
    /// ground's layer) by less than `stall_gain` of it. 0 views: off.
    int stall_views = 5;
    double stall_gain = 0.0005;       ///< a fraction of the seen facade (0.0005 = 0.05 %)
    /// Before its next-best views, stage 2 takes one link view for each scan the robot's
    /// registration did not place: halfway along the roadmap to the nearest registered
    /// scan, so that the final pose graph can join it by two shorter pairs (a surveyor's
    /// linking set-up). Link views count as views; the stall rule leaves them out.
    bool link_views = true;
    double link_min_apart_m = 10;     ///< no link view for a scan nearer than this to a registered one
    double link_reach_m = 15;         ///< a link view stands at most this far along the roadmap from its scan
  } stage2;

  /// Unmapped obstacles met on the way (issue 14, item 4).
  struct Obstacles {
    int max_replans = 4;             ///< replans per view before it is skipped ("blocked N times")
    double back_off_m = 1.0;         ///< the robot backs away this far from what blocked it
    /// Obstacles put on the map at most: past that, what blocks the robot is more likely
    /// a map that is wrong than a site full of parked vans, and paving the map would clog
    /// the roadmap (issue 14, item 4).
    int max_obstacles = 40;
    double sense_range_m = 10;       ///< the look at what blocked reaches this far
    double link_distance_m = 0.6;    ///< returns closer than this are one object
    double map_margin_m = 0.5;       ///< returns this near the map's walls are the map's own
    double fallback_half_m = 1.5;    ///< half the side of the square put down when the look sees nothing
    double max_reach_m = 6;          ///< an obstacle's footprint holds returns this near the point that blocked
  } obstacles;

  /// The models delivered and used while driving.
  struct Model {
    double registration_cell_m = 0.08;  ///< thinning of the model scans register against
    double mesh_voxel_m = 0.1;          ///< the merged mesh's TSDF voxel
  } model;

  /// BadInput naming the key ("stage2.off_facade_weight must be in 0..1").
  void validate() const;
  /// Every key with its value, grouped as in the file.
  std::string to_json_text() const;
  /// Overrides from a JSON text; `source` names it in errors (the file's path).
  void merge_json_text(const std::string& text, const std::string& source);
  /// "group.key: A -> B" for each key that differs, in file order.
  std::vector<std::string> differences(const MissionConfig& other) const;
  /// A Markdown table of every key: group.key, default, unit, meaning.
  static std::string describe();
};

}  // namespace vantage::jobs
