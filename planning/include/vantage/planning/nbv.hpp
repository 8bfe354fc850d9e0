#pragma once
// Next-best view from the three-state voxel model (seed section 5).
//
// Candidates are ground-plane cells inside the 2-D free space (PlanningScene::is_free:
// site minus obstacles and keep-outs, minus the robot radius) at the scanner's height.
// Targets are frontier voxels (unseen with a seen-empty face neighbour). The seed's
// tally: the ray from a target's centre to a candidate's centre counts for that
// candidate when it passes
//  - the occlusion constraint: every voxel the closed segment touches, except the two
//    endpoint voxels, is seen-empty (an occupied or an unseen one blocks it; a segment
//    through a voxel edge or corner touches every voxel sharing it), and
//  - the range constraint: min_range <= length <= max_range,
//  - when enabled, the field-of-view constraint: the ray's elevation seen from the
//    candidate (from its voxel centre to the target's) lies within the scanner's
//    vertical field of view [min_elevation, max_elevation] (a facade's top, steeply
//    above a near candidate, is out of a scanner's view),
//  - and, when enabled, the grazing-angle constraint: the angle between the ray and the
//    surface normal estimated at the target (the direction that best separates its
//    unseen from its seen-empty neighbours, seed section 5) is at most max_grazing;
//    with grazing_weight each ray counts cos(angle) in the weighted gain instead.
// Score (seed section 5, "a weighted sum"): with W the weighted gain and Wmax its best,
//   score = W + Wmax * (overlap_weight * O + localization_weight * L
//                       - travel_weight * d / diagonal),
// O the fraction of the seen surface (occupied voxels with an empty face neighbour)
// visible from the candidate, L a coverage map's value in [0, 1] at the candidate, d the
// straight-line distance from `from`, diagonal that of the volume's ground box.
// Target weights (optional, NbvTargets): a prior per target in [0, 1] (say, how likely
// it is facade); each ray then counts its weight times the target's in the weighted
// gain, and the gain, the best gain and termination are in weighted targets.
// Termination: done when no candidate would resolve min_gain targets.
//
// Coordinates: voxel indices of the volume; a voxel (i, j, k) has its centre at
// (index + 0.5) * voxel_size in the world frame (metres). Everything is deterministic:
// ties go to the lowest candidate index; weighted sums are integers (1e-6 units).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "vantage/mapping/png_image.hpp"
#include "vantage/mapping/voxel_grid.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

class PlanningScene;
using mapping::DenseVolume;
using mapping::Index3;

struct NbvConfig {
  double min_range = 1.0;        ///< metres
  double max_range = 100.0;      ///< metres (the seed's scanner)
  double scanner_height = 1.5;   ///< metres above z = 0; candidates sit in that voxel layer
  double max_grazing = 1.5707963267948966;  ///< radians; pi/2 = constraint off
  /// Radians: the scanner's vertical field of view (elevation above the horizontal);
  /// -pi/2 and pi/2 = constraint off.
  double min_elevation = -1.5707963267948966, max_elevation = 1.5707963267948966;
  bool grazing_weight = false;   ///< weight rays by cos(grazing) instead of rejecting
  double overlap_weight = 0;     ///< >= 0
  double travel_weight = 0;      ///< >= 0
  double localization_weight = 0;  ///< >= 0
  std::optional<Point2> from;    ///< current position (world, metres) for the travel term
  std::int64_t min_gain = 10;    ///< terminate below this many targets
  /// Metres between candidates in x and y, rounded to whole ground cells (at least one):
  /// a length, so that finer voxels do not multiply the candidates (and the tally's
  /// time) by the square of the refinement.
  double candidate_step = 1.0;
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
  /// candidate_step in ground cells of `voxel_size` metres: the nearest whole number, >= 1.
  int candidate_cells(double voxel_size) const;
  bool grazing_on() const noexcept { return grazing_weight || max_grazing < 1.5707963267948966; }
  bool fov_on() const noexcept { return min_elevation > -1.5707963267948966 || max_elevation < 1.5707963267948966; }
};

/// Per-target weights in thousandths (0..1000): 1000 counts a ray in full, 0 not at all.
/// Empty: every target 1000.
using TargetWeights = std::vector<std::uint16_t>;

/// The targets of one decision and their weights (weights empty, or one per target).
struct NbvTargets {
  std::vector<Index3> targets;
  TargetWeights weights;
};

/// Per-candidate tallies: count (rays passing every hard constraint) and the weighted
/// gain in 1e-6 units (count * 1e6 without grazing_weight).
struct Tally {
  std::vector<std::int64_t> count;
  std::vector<std::int64_t> weighted;
};

/// The candidate layer index of `config.scanner_height`.
int candidate_layer(const DenseVolume& volume, const NbvConfig& config);

/// Free-space ground cells of the volume's x-y box at `layer`, every `step`-th cell in
/// x and y (indices that are multiples of step; parallel over rows). Callers with an
/// NbvConfig pass config.candidate_cells(volume.voxel_size).
std::vector<Index3> nbv_candidates(const PlanningScene& scene, const DenseVolume& volume, int layer,
                                   int step = 1);

/// Surface normal at a target (seed section 5, grazing-angle constraint): the direction
/// from its unseen towards its seen-empty 26-neighbours; zero when there is none.
Eigen::Vector3d target_normal(const DenseVolume& volume, const Index3& t);

/// Bits k = 0..5 (faces -x, +x, -y, +y, -z, +z) of the seen-empty face neighbours of t.
std::uint8_t open_faces(const DenseVolume& volume, const Index3& t);

/// The open face (0..5, as in open_faces) through which a target is seen from direction
/// d (target to viewer): the one d lies furthest out of (largest component along its
/// axis, the first on ties); -1 when d lies out of none. The tallies and the mission's
/// give-up test trace the ray from that face's empty neighbour, not from the target's
/// centre: a ray from the centre of a facade voxel seen more than 45 deg off its face
/// (a tall wall's upper floors from the street) crosses the wall's next voxel first,
/// so every steep view of a wall would count as blocked by the wall itself.
int open_face_towards(std::uint8_t faces, const Eigen::Vector3d& d);
/// The unit offset of face k (0..5) from a voxel to that neighbour.
Index3 face_offset(int face);

/// Seen surface: occupied voxels with a seen-empty face neighbour (overlap targets).
std::vector<Index3> seen_surface(const DenseVolume& volume);

/// The seed's loops as written: every target, every candidate, the whole ray traced
/// (from the open face towards the candidate, see open_face_towards), then the
/// constraints checked. The reference for tally_fast.
Tally tally_brute_force(const DenseVolume& volume, const std::vector<Index3>& targets,
                        const std::vector<Index3>& candidates, const NbvConfig& config,
                        bool grazing = true, const TargetWeights& weights = {});

/// The same tallies, fast: candidates within range only (a disk on the candidate
/// layer, visited through per-row candidate lists), rays stopped at their first blocking
/// voxel, endpoint neighbourhoods tabled once per open face and candidate (first
/// steps), targets with no open face skipped, empty space skipped in
/// jumps (a coarse level of all-empty 4^3 blocks), parallel over targets in the
/// caller's arena.
/// `cancelled` is polled between tasks (a Cancelled Error when it returns true).
Tally tally_fast(const DenseVolume& volume, const std::vector<Index3>& targets,
                 const std::vector<Index3>& candidates, const NbvConfig& config, bool grazing = true,
                 const std::function<bool()>& cancelled = {}, const TargetWeights& weights = {});

/// Localization preference in [0, 1] at a ground position (seed section 5: GPS or WiFi
/// coverage maps from the simulator or the localization module).
using CoverageMap = std::function<double(const Point2&)>;

/// GPS sky view from building heights: the mean over `azimuths` directions of
/// 1 - sin(elevation of the highest building edge seen), antenna at `antenna_height`
/// (metres); buildings without a height count as `default_height`.
CoverageMap gps_sky_view(const SiteMap& map, double antenna_height = 1.5,
                         double default_height = 10.0, int azimuths = 36);

struct NbvResult {
  bool found = false;  ///< at least one candidate
  bool done = false;   ///< best gain < min_gain: terminate
  std::size_t best = 0;
  Index3 best_voxel = Index3::Zero();
  Eigen::Vector3d best_position = Eigen::Vector3d::Zero();  ///< world, metres
  std::int64_t gain = 0;      ///< targets the best candidate resolves (weighted, with weights)
  std::int64_t max_gain = 0;  ///< over all candidates
  double score = 0;
  std::size_t frontier = 0, candidates = 0;
  Tally tally;
  std::vector<double> scores;
};

/// The map prior of a decision: unseen voxels above the ground's layer and outside every
/// building and obstacle footprint of `map` (or above a building's mapped height, plus a
/// voxel) are taken as empty air, and unseen voxels of the layer holding z = 0 outside
/// the footprints as ground (occupied). The frontier is then the unseen facade itself
/// rather than the edge of the air seen so far, and a view across unseen air to a tall
/// facade counts: the seen air alone never reaches the upper floors of a tower behind
/// lower houses (issue 14, Higashimurayama). Unmapped things in that air (trees, vans)
/// block once a scan has seen them. Footprints in the volume's world frame (metres).
/// A dissolved block stands to the height of the part over each column (mapped_height_at).
void assume_open_air(DenseVolume& volume, const SiteMap& map);

/// The map with the heights it leaves unknown (a building, or a part of a block, with no
/// height tag: most of OpenStreetMap) taken from what the scans saw: the top of the
/// highest seen-occupied voxel on or inside its footprint (within a voxel of its outline),
/// once some scan stood where the scanner's field of view (up to `max_elevation` above
/// the horizontal, within `max_range`) reached three voxels above that top: the rays
/// aimed above it found no wall. Otherwise the height stays unknown. Without this, an
/// unknown height stands as walls up to the top of the decision volume, above a real
/// roof, where no scan will ever see anything (issue 14: Oulu, 23 of 31 buildings).
/// `scanners` are the scan positions (world frame).
SiteMap with_seen_heights(const SiteMap& map, const DenseVolume& seen, const std::vector<Eigen::Vector3d>& scanners,
                          double max_elevation, double max_range);

/// The height the map gives a building or obstacle at p, a point of its footprint: for a
/// block dissolved from several footprints (MapFeature::parts), the tallest part that
/// holds p, else (between parts) its lowest part's, as the simulated scene builds it;
/// else the feature's own. Nullopt where it is not known (a part without a height).
/// The block's own height is its tallest part's: over its lower parts it would stand
/// as walls above their roofs that no scan will ever see.
std::optional<double> mapped_height_at(const MapFeature& feature, const Point2& p);

/// One decision: frontier, tally (fast, or brute force), constraints, score.
NbvResult next_best_view(const DenseVolume& volume, const std::vector<Index3>& candidates,
                         const NbvConfig& config, const CoverageMap& localization = {},
                         bool brute_force = false, const std::function<bool()>& cancelled = {});
/// The same over given targets (with their weights) instead of the volume's frontier.
/// BadInput when there are weights but not one per target.
NbvResult next_best_view(const DenseVolume& volume, const NbvTargets& targets,
                         const std::vector<Index3>& candidates, const NbvConfig& config,
                         const CoverageMap& localization = {}, bool brute_force = false,
                         const std::function<bool()>& cancelled = {});

/// Seed Fig. 14: the candidate layer seen from above, one cell per voxel, `scale`
/// pixels each, north up: unseen yellow (green inside a building footprint), occupied
/// black, empty white, earlier scan positions red, the chosen view orange.
mapping::RgbImage nbv_figure(const DenseVolume& volume, int layer, const SiteMap* map,
                             const std::vector<Eigen::Vector3d>& scan_positions,
                             const std::optional<Eigen::Vector3d>& chosen, int scale = 0);

}  // namespace vantage::planning
