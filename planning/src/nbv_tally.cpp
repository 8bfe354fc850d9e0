// The seed's next-best-view tally (section 5): brute force as the seed writes it, and a
// fast version that returns identical tallies.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "nbv_ray.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/planning/nbv.hpp"

namespace vantage::planning {

namespace {

using mapping::VoxelState;

struct Strides {
  std::ptrdiff_t s[3];
  explicit Strides(const DenseVolume& v)
      : s{1, v.dims.x(), static_cast<std::ptrdiff_t>(v.dims.x()) * v.dims.y()} {}
};

// What both tallies decide for one ray that passed the occlusion test: the range
// constraint, then the grazing constraint and weight (1e-6 units; -1 = rejected).
struct PairRule {
  double min2, max2, vs2, cos_max;
  bool grazing, weight, fov;
  double tan_min, tan_max;  ///< of the elevation limits (finite stand-ins for +-90 deg)
  PairRule(const NbvConfig& c, double vs, bool use_grazing)
      : min2(c.min_range * c.min_range), max2(c.max_range * c.max_range), vs2(vs * vs),
        cos_max(std::cos(c.max_grazing)), grazing(use_grazing && c.grazing_on()),
        weight(use_grazing && c.grazing_weight), fov(use_grazing && c.fov_on()),
        tan_min(c.min_elevation <= -1.5707963267948966 ? -1e300 : std::tan(c.min_elevation)),
        tan_max(c.max_elevation >= 1.5707963267948966 ? 1e300 : std::tan(c.max_elevation)) {}
  bool in_range(std::int64_t q) const {
    const double l2 = static_cast<double>(q) * vs2;
    return l2 >= min2 && l2 <= max2;
  }
  /// d = candidate - target: the target lies at elevation atan(-d.z / |d.xy|) as seen
  /// from the candidate.
  bool in_fov(const Index3& d) const {
    if (!fov) return true;
    // sqrt of the exact integer sum: std::hypot is several times slower here.
    const double h = std::sqrt(static_cast<double>(static_cast<std::int64_t>(d.x()) * d.x() +
                                                   static_cast<std::int64_t>(d.y()) * d.y()));
    const double up = -static_cast<double>(d.z());
    return up >= tan_min * h && up <= tan_max * h;
  }
  std::int64_t weight_of(const Eigen::Vector3d& n, const Index3& d, std::int64_t q) const {
    if (!grazing || n.isZero() || q == 0) return 1000000;
    const double c = n.dot(d.cast<double>()) / std::sqrt(static_cast<double>(q));
    if (c < cos_max) return -1;
    return weight ? std::llround(std::max(c, 0.0) * 1e6) : 1000000;
  }
};

const Index3 kFaceOffsets[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};  // face_offset

// Bits (dx+1) + 3(dy+1) + 9(dz+1) of the 26-neighbours that are not seen-empty.
std::uint32_t blocked_neighbours(const DenseVolume& v, const Index3& c) {
  std::uint32_t m = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (v.at(c + Index3(dx, dy, dz)) != VoxelState::empty) m |= 1u << ((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1));
  return m;
}

// The first voxels a segment touches after its start step along the axes of largest
// |d| (the last before its end, by symmetry): every non-empty subset of those steps.
// Which of them are blocked depends only on the start's blocked 26-neighbours and on
// the "dominant offset" F (sign of d on the axes of largest |d|, 0 elsewhere), so it is
// tabled once per target and per candidate as bit F of `all` (any subset blocked) and
// `proper` (any proper subset: a one-step ray, whose full step is the other endpoint).
struct DirBlocked {
  // For each code f, the neighbour bits of all / of the proper non-empty subsets of its
  // steps; built once, so that tabling a target costs 27 AND-and-tests.
  struct Subsets {
    std::uint32_t all[27] = {}, proper[27] = {};
    Subsets() {
      for (int f = 0; f < 27; ++f) {
        const int fo[3] = {f % 3 - 1, f / 3 % 3 - 1, f / 9 - 1};
        int axes = 0;
        for (int i = 0; i < 3; ++i)
          if (fo[i] != 0) axes |= 1 << i;
        for (int sub = 1; sub < 8; ++sub) {
          if ((sub & axes) != sub) continue;
          int bit = 13;
          for (int i = 0; i < 3; ++i)
            if (sub & (1 << i)) bit += fo[i] * (i == 0 ? 1 : i == 1 ? 3 : 9);
          all[f] |= 1u << bit;
          if (sub != axes) proper[f] |= 1u << bit;
        }
      }
    }
  };
  std::uint32_t all = 0, proper = 0;
  explicit DirBlocked(std::uint32_t mask) {
    static const Subsets sets;
    for (int f = 0; f < 27; ++f) {
      all |= static_cast<std::uint32_t>((mask & sets.all[f]) != 0) << f;
      proper |= static_cast<std::uint32_t>((mask & sets.proper[f]) != 0) << f;
    }
  }
  /// The ray's first step from here along offset code f is blocked; m = max |d|.
  bool blocked(int f, int m) const { return m != 0 && (((m == 1 ? proper : all) >> f) & 1u); }
};

// The dominant-offset code of d (see DirBlocked) and max |d|; 26 - f is that of -d.
inline int dominant_code(const Index3& d, int& m) {
  const int ax = std::abs(d.x()), ay = std::abs(d.y()), az = std::abs(d.z());
  m = std::max({ax, ay, az});
  auto sgn = [m](int v, int a) { return a == m ? (v > 0) - (v < 0) : 0; };
  return 13 + sgn(d.x(), ax) + 3 * sgn(d.y(), ay) + 9 * sgn(d.z(), az);
}

// The voxels that last blocked a target's rays. Rays from one target to neighbouring
// candidates run close together near the target, where most of them are blocked (on a
// campus, 71 % of the blocked rays in the first quarter of their length), so a voxel
// that blocked one often blocks the next. A ray that touches one of them is blocked
// exactly (segment_touches: the voxel is not seen-empty and lies on the ray's walk);
// the others are walked. Most recent first.
class OccluderCache {
 public:
  bool blocks(const Index3& a, const Index3& b) {
    for (int k = 0; k < size_; ++k)
      if (voxels_[k] != b && detail::segment_touches(a, b, voxels_[k])) {
        std::rotate(voxels_, voxels_ + k, voxels_ + k + 1);
        return true;
      }
    return false;
  }
  void add(const Index3& x) {
    std::copy_backward(voxels_, voxels_ + std::min(size_, kSize - 1), voxels_ + std::min(size_ + 1, kSize));
    voxels_[0] = x;
    size_ = std::min(size_ + 1, kSize);
  }

 private:
  static constexpr int kSize = 4;
  Index3 voxels_[kSize];
  int size_ = 0;
};

// open_face_towards in integers, for a row of candidates (dy, dz fixed): the y and z
// faces' best (the first of the largest positive components; -1: none) is the same for
// the whole row, and `out` its component. An x face wins where its component is
// positive and at least as large (it comes first in open_face_towards' order).
int row_face(std::uint8_t faces, int dy, int dz, int& out) {
  int face = -1;
  out = 0;
  for (int k = 2; k < 6; ++k) {
    const int c = (k % 2 ? 1 : -1) * (k < 4 ? dy : dz);
    if ((faces >> k & 1u) && c > out) face = k, out = c;
  }
  return face;
}

void check_inputs(const DenseVolume& v, const std::vector<Index3>& targets, const std::vector<Index3>& cands,
                  const TargetWeights& weights) {
  if (!weights.empty() && weights.size() != targets.size())
    throw bad_input("next-best view: " + std::to_string(weights.size()) + " target weights for " +
                    std::to_string(targets.size()) + " targets");
  for (std::uint16_t w : weights)
    if (w > 1000) throw bad_input("next-best view: a target weight above 1000 (thousandths)");
  if (v.states.size() != static_cast<std::size_t>(v.dims.prod())) throw bad_input("dense volume: size does not match dims");
  for (const Index3& t : targets)
    if (!v.contains(t)) throw bad_input("next-best view: a target lies outside the volume");
  for (const Index3& c : cands)
    if (!v.contains(c)) throw bad_input("next-best view: a candidate lies outside the volume");
}

}  // namespace

Eigen::Vector3d target_normal(const DenseVolume& v, const Index3& t) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Index3 o(dx, dy, dz);
        if (o.isZero() || !v.contains(t + o)) continue;
        const VoxelState s = v.at(t + o);
        if (s == VoxelState::empty) n += o.cast<double>().normalized();
        if (s == VoxelState::unseen) n -= o.cast<double>().normalized();
      }
  const double len = n.norm();
  return len > 1e-9 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

std::uint8_t open_faces(const DenseVolume& v, const Index3& t) {
  std::uint8_t m = 0;
  for (int k = 0; k < 6; ++k) {
    const Index3 n = t + face_offset(k);
    if (v.contains(n) && v.at(n) == VoxelState::empty) m |= static_cast<std::uint8_t>(1u << k);
  }
  return m;
}

Index3 face_offset(int face) {
  Index3 o = Index3::Zero();
  o[face / 2] = face % 2 ? 1 : -1;
  return o;
}

int open_face_towards(std::uint8_t faces, const Eigen::Vector3d& d) {
  int best = -1;
  double out = 0;
  for (int k = 0; k < 6; ++k) {
    const double c = k % 2 ? d[k / 2] : -d[k / 2];
    if ((faces >> k & 1u) && c > out) {
      best = k;
      out = c;
    }
  }
  return best;
}

int candidate_layer(const DenseVolume& volume, const NbvConfig& config) {
  return static_cast<int>(std::floor(config.scanner_height / volume.voxel_size));
}

std::vector<Index3> seen_surface(const DenseVolume& v) {
  std::vector<Index3> out;
  for (int z = 0; z < v.dims.z(); ++z)
    for (int y = 0; y < v.dims.y(); ++y)
      for (int x = 0; x < v.dims.x(); ++x) {
        const Index3 i = v.origin + Index3(x, y, z);
        if (v.at(i) != VoxelState::occupied) continue;
        for (int k = 0; k < 6; ++k) {
          Index3 o = Index3::Zero();
          o[k / 2] = k % 2 ? 1 : -1;
          if (v.at(i + o) == VoxelState::empty) {
            out.push_back(i);
            break;
          }
        }
      }
  return out;
}

Tally tally_brute_force(const DenseVolume& v, const std::vector<Index3>& targets,
                        const std::vector<Index3>& cands, const NbvConfig& config, bool grazing,
                        const TargetWeights& weights) {
  config.validate();
  check_inputs(v, targets, cands, weights);
  const PairRule rule(config, v.voxel_size, grazing);
  const Strides st(v);
  Tally out{std::vector<std::int64_t>(cands.size(), 0), std::vector<std::int64_t>(cands.size(), 0)};
  for (std::size_t ti = 0; ti < targets.size(); ++ti) {
    const Index3& t = targets[ti];
    const std::int64_t tw = weights.empty() ? 1000 : weights[ti];
    if (tw == 0) continue;  // counts nothing
    const Eigen::Vector3d n = rule.grazing ? target_normal(v, t) : Eigen::Vector3d::Zero();
    const std::uint8_t faces = open_faces(v, t);
    for (std::size_t c = 0; c < cands.size(); ++c) {
      const Index3 d = cands[c] - t;
      const int face = open_face_towards(faces, d.cast<double>());
      if (face < 0) continue;
      const Index3 a = t + face_offset(face);
      const bool clear = detail::segment_clear<false>(v.states.data(), st.s, a, cands[c],
                                                      static_cast<std::ptrdiff_t>(v.offset(a)),
                                                      static_cast<std::ptrdiff_t>(v.offset(cands[c])));
      const std::int64_t q = d.cast<std::int64_t>().squaredNorm();
      if (!clear || !rule.in_range(q) || !rule.in_fov(d)) continue;
      const std::int64_t w = rule.weight_of(n, d, q);
      if (w < 0) continue;
      ++out.count[c];
      out.weighted[c] += w * tw / 1000;
    }
  }
  return out;
}

Tally tally_fast(const DenseVolume& v, const std::vector<Index3>& targets, const std::vector<Index3>& cands,
                 const NbvConfig& config, bool grazing, const std::function<bool()>& cancelled,
                 const TargetWeights& weights) {
  config.validate();
  check_inputs(v, targets, cands, weights);
  const std::size_t nc = cands.size();
  Tally out{std::vector<std::int64_t>(nc, 0), std::vector<std::int64_t>(nc, 0)};
  if (nc == 0 || targets.empty()) return out;
  const int layer = cands.front().z();
  for (const Index3& c : cands)
    if (c.z() != layer) throw bad_input("next-best view: candidates must share one voxel layer");
  const PairRule rule(config, v.voxel_size, grazing);
  const Strides st(v);
  const int ny = v.dims.y();
  // Candidates by row of the layer, sorted by x (compressed rows): a target visits only
  // the candidates inside its range disk, not every cell of it (with candidates every
  // n cells, a cell scan would look at n^2 empty cells per candidate). And every
  // candidate's blocked neighbours, shared by all the rays that end there.
  std::vector<std::size_t> row_start(static_cast<std::size_t>(ny) + 1, 0);
  for (const Index3& c : cands) ++row_start[static_cast<std::size_t>(c.y() - v.origin.y()) + 1];
  for (int y = 0; y < ny; ++y) row_start[y + 1] += row_start[y];
  std::vector<std::pair<int, std::int32_t>> row_cands(nc);
  {
    std::vector<std::size_t> fill(row_start.begin(), row_start.end() - 1);
    for (std::size_t c = 0; c < nc; ++c)
      row_cands[fill[static_cast<std::size_t>(cands[c].y() - v.origin.y())]++] = {cands[c].x() - v.origin.x(),
                                                                                   static_cast<std::int32_t>(c)};
    for (int y = 0; y < ny; ++y) std::sort(row_cands.begin() + row_start[y], row_cands.begin() + row_start[y + 1]);
  }
  std::vector<DirBlocked> cblocked;
  cblocked.reserve(nc);
  for (std::size_t c = 0; c < nc; ++c) cblocked.emplace_back(blocked_neighbours(v, cands[c]));
  const double r2 = config.max_range * config.max_range / rule.vs2;
  const int reach = static_cast<int>(std::floor(std::sqrt(r2))) + 1;
  const std::vector<std::uint8_t> room = detail::empty_room(v, layer);
  auto index_of = [&](std::ptrdiff_t o) {
    const std::ptrdiff_t nx = v.dims.x(), nxy = nx * v.dims.y();
    return Index3(v.origin + Index3(static_cast<int>(o % nx), static_cast<int>(o % nxy / nx), static_cast<int>(o / nxy)));
  };
  struct Local {
    std::vector<std::int64_t> count, weighted;
  };
  tbb::enumerable_thread_specific<Local> locals([nc] { return Local{std::vector<std::int64_t>(nc, 0), std::vector<std::int64_t>(nc, 0)}; });
  std::atomic<bool> stop{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, targets.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
    if (stop.load(std::memory_order_relaxed) || (cancelled && cancelled())) {
      stop = true;
      return;
    }
    Local& l = locals.local();
    for (std::size_t ti = r.begin(); ti != r.end(); ++ti) {
      const Index3& t = targets[ti];
      const std::int64_t tw = weights.empty() ? 1000 : weights[ti];
      if (tw == 0) continue;  // counts nothing
      const int dz = layer - t.z();
      if (static_cast<double>(dz) * dz > r2) continue;  // range pruning: no candidate reachable
      // Rays leave through an open face (open_face_towards): its empty neighbour's
      // blocked neighbours, tabled once per face. A target with none sees no candidate.
      const std::uint8_t faces = open_faces(v, t);
      if (faces == 0) continue;
      DirBlocked fblocked[6] = {DirBlocked(0), DirBlocked(0), DirBlocked(0), DirBlocked(0), DirBlocked(0), DirBlocked(0)};
      for (int k = 0; k < 6; ++k)
        if (faces >> k & 1u) fblocked[k] = DirBlocked(blocked_neighbours(v, t + face_offset(k)));
      const Eigen::Vector3d n = rule.grazing ? target_normal(v, t) : Eigen::Vector3d::Zero();
      const Index3 lt = t - v.origin;
      OccluderCache occluders;
      const bool minus_x = faces & 1u, plus_x = faces & 2u;
      for (int dy = std::max(-reach, -lt.y()); dy <= std::min(reach, ny - 1 - lt.y()); ++dy) {
        const double rem = r2 - static_cast<double>(dz) * dz - static_cast<double>(dy) * dy;
        if (rem < 0) continue;
        int yz_out = 0;
        const int yz_face = row_face(faces, dy, dz, yz_out);
        if (yz_face < 0 && !minus_x && !plus_x) continue;  // no face opens towards this row
        const int xr = static_cast<int>(std::floor(std::sqrt(rem))) + 1;
        // Without a y or z face, only the open x side of the row can see the target.
        const int x_lo = lt.x() - (yz_face < 0 && !minus_x ? -1 : xr);
        const int x_hi = lt.x() + (yz_face < 0 && !plus_x ? -1 : xr);
        const auto row_end = row_cands.begin() + row_start[static_cast<std::size_t>(lt.y() + dy) + 1];
        auto it = std::lower_bound(row_cands.begin() + row_start[static_cast<std::size_t>(lt.y() + dy)], row_end,
                                   std::pair<int, std::int32_t>{x_lo, -1});
        for (; it != row_end && it->first <= x_hi; ++it) {
          const std::int32_t c = it->second;
          const Index3 d(it->first - lt.x(), dy, dz);
          const std::int64_t q = d.cast<std::int64_t>().squaredNorm();
          if (!rule.in_range(q) || !rule.in_fov(d)) continue;
          const int x_out = d.x() > 0 ? (plus_x ? d.x() : 0) : (minus_x ? -d.x() : 0);
          const int face = x_out > 0 && x_out >= yz_out ? (d.x() > 0 ? 1 : 0) : yz_face;
          if (face < 0) continue;
          const Index3& fo = kFaceOffsets[face];
          int m = 0;
          const int f = dominant_code(d - fo, m);
          if (fblocked[face].blocked(f, m) || cblocked[static_cast<std::size_t>(c)].blocked(26 - f, m)) continue;
          const std::int64_t w = rule.weight_of(n, d, q);
          if (w < 0) continue;
          const Index3& b = cands[static_cast<std::size_t>(c)];
          const Index3 a = t + fo;
          if (occluders.blocks(a, b)) continue;
          const std::ptrdiff_t blocker = detail::segment_blocker_skip(v.states.data(), room.data(), st.s, a, b,
                                                                      static_cast<std::ptrdiff_t>(v.offset(a)),
                                                                      static_cast<std::ptrdiff_t>(v.offset(b)));
          if (blocker >= 0) {
            occluders.add(index_of(blocker));
            continue;
          }
          ++l.count[static_cast<std::size_t>(c)];
          l.weighted[static_cast<std::size_t>(c)] += w * tw / 1000;
        }
      }
    }
  });
  if (stop) throw Error(ErrorKind::Cancelled, "next-best-view tally cancelled");
  for (const Local& l : locals)
    for (std::size_t c = 0; c < nc; ++c) {
      out.count[c] += l.count[c];
      out.weighted[c] += l.weighted[c];
    }
  return out;
}

}  // namespace vantage::planning
