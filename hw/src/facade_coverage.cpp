// FacadeCoverage: the patches of facade_patches.cpp in a spatial hash, and the
// parallel point query that marks them covered (facade_coverage.hpp).
#include "vantage/hw/facade_coverage.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <utility>

#include "facade_patches.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::hw {

void FacadeCoverageConfig::validate() const {
  auto fail = [](const char* field, const char* why) {
    throw bad_input(std::string("facade coverage: ") + field + " " + why);
  };
  if (!(patch_size >= 0.01 && patch_size <= 10)) fail("patch_size", "must be in [0.01, 10] m");
  if (!(tolerance >= 0 && tolerance <= patch_size)) fail("tolerance", "must be in [0, patch_size] m");
  if (!(max_tilt >= 0 && max_tilt <= M_PI / 4)) fail("max_tilt", "must be in [0, 45] deg");
  if (!(visibility_offset >= 0 && visibility_offset <= 1)) fail("visibility_offset", "must be in [0, 1] m");
  if (visibility_samples < 1 || visibility_samples > 16) fail("visibility_samples", "must be in [1, 16]");
  if (kinds.empty()) fail("kinds", "must name at least one object kind");
}

namespace {

// The coarse spatial hash: 1 m cells, each listing the facets whose patches (widened by
// the tolerance) reach into it. A point then finds its patch on each such facet by
// arithmetic on the facet's patch grid (facade_patches.hpp), so the index stays small
// (a few entries per square metre of wall) and a query touches little memory.
constexpr double kCell = 1.0;
constexpr int kBits = 21;
constexpr std::int64_t kBias = std::int64_t{1} << (kBits - 1);
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kBias) << (2 * kBits)) |
         (static_cast<std::uint64_t>(y + kBias) << kBits) | static_cast<std::uint64_t>(z + kBias);
}
bool in_range(std::int64_t c) { return c >= -kBias && c < kBias; }
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 31)) * 0x7fb5d329728ea185ull;
  z = (z ^ (z >> 27)) * 0x81dadef4bc2dd44dull;
  return z ^ (z >> 33);
}

// The patch data the final test needs, packed (44 bytes).
struct QueryPatch {
  Eigen::Vector3f origin, normal, u;
  float half_u, half_v;
};

struct Slot {
  std::uint64_t key = kEmpty;
  std::uint32_t begin = 0, end = 0;  // range in Impl::entries
};

}  // namespace

struct FacadeCoverage::Impl {
  FacadeCoverageConfig config;
  std::vector<FacadePatch> patches;
  std::vector<std::string> object_ids;  // SceneObject::id by object index
  std::vector<QueryPatch> query;
  std::vector<detail::FacetGrid> facets;
  std::vector<std::uint32_t> cells;    // facet patch grids
  std::vector<std::uint32_t> entries;  // facet indices, grouped by coarse cell
  std::vector<Slot> table;             // open addressing, linear probing
  std::uint64_t mask = 0;
  double size = 0.25, reach = 0.051;  // patch size; the tolerance plus 1 mm of slack
  float tol = 0.05f;
  std::unique_ptr<std::atomic<std::uint8_t>[]> covered;
  double facade_area = 0, covered_area = 0;
  std::size_t covered_count = 0;

  Slot* slot(std::uint64_t key, bool insert) {
    for (std::uint64_t h = mix(key) & mask;; h = (h + 1) & mask) {
      Slot& s = table[h];
      if (s.key == key) return &s;
      if (s.key == kEmpty) {
        if (!insert) return nullptr;
        s.key = key;
        return &s;
      }
    }
  }
  const Slot* find(std::uint64_t key) const {
    for (std::uint64_t h = mix(key) & mask;; h = (h + 1) & mask) {
      if (table[h].key == key) return &table[h];
      if (table[h].key == kEmpty) return nullptr;
    }
  }

  void build_index() {
    query.resize(patches.size());
    std::vector<std::vector<std::uint64_t>> keys(facets.size());
    std::atomic<bool> outside{false};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, facets.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const detail::FacetGrid& g = facets[f];
        for (std::size_t i = g.first_patch; i < g.first_patch + g.patch_count; ++i) {
          const FacadePatch& p = patches[i];
          query[i] = {p.origin, p.normal, p.u, p.half_u, p.half_v};
          const Eigen::Vector3d o = p.origin.cast<double>();
          const Eigen::Vector3d ext = p.u.cast<double>().cwiseAbs() * (p.half_u + reach) +
                                      p.v().cast<double>().cwiseAbs() * (p.half_v + reach) +
                                      p.normal.cast<double>().cwiseAbs() * reach;
          std::int64_t lo[3], hi[3];
          for (int k = 0; k < 3; ++k) {
            lo[k] = static_cast<std::int64_t>(std::floor((o[k] - ext[k]) / kCell));
            hi[k] = static_cast<std::int64_t>(std::floor((o[k] + ext[k]) / kCell));
            if (!in_range(lo[k]) || !in_range(hi[k])) outside = true;
          }
          if (outside) return;
          for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
            for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
              for (std::int64_t z = lo[2]; z <= hi[2]; ++z) keys[f].push_back(pack(x, y, z));
        }
        std::sort(keys[f].begin(), keys[f].end());
        keys[f].erase(std::unique(keys[f].begin(), keys[f].end()), keys[f].end());
      }
    });
    if (outside) {
      throw bad_input("facade coverage: the scene reaches beyond +-" +
                      std::to_string(static_cast<double>(kBias) * kCell) + " m of the origin");
    }
    std::size_t total = 0;
    for (const auto& k : keys) total += k.size();
    std::size_t n = 16;
    while (n < 2 * total) n *= 2;
    table.assign(n, Slot{});
    mask = n - 1;
    // Count, then fill in facet order: a cell lists its facets in ascending order.
    for (const auto& fk : keys) {
      for (std::uint64_t k : fk) ++slot(k, true)->end;
    }
    std::uint32_t at = 0;
    for (Slot& s : table) {
      if (s.key == kEmpty) continue;
      s.begin = at;
      at += s.end;
      s.end = s.begin;
    }
    entries.resize(at);
    for (std::size_t f = 0; f < keys.size(); ++f) {
      for (std::uint64_t k : keys[f]) entries[slot(k, false)->end++] = static_cast<std::uint32_t>(f);
    }
  }

  // Marks the patches p covers; true when there is at least one.
  bool mark(const Eigen::Vector3f& p) {
    const auto x = static_cast<std::int64_t>(std::floor(p.x() / kCell));
    const auto y = static_cast<std::int64_t>(std::floor(p.y() / kCell));
    const auto z = static_cast<std::int64_t>(std::floor(p.z() / kCell));
    if (!in_range(x) || !in_range(y) || !in_range(z)) return false;
    const Slot* s = find(pack(x, y, z));
    if (!s) return false;
    const Eigen::Vector3d pd = p.cast<double>();
    bool on = false;
    for (std::uint32_t e = s->begin; e < s->end; ++e) {
      const detail::FacetGrid& g = facets[entries[e]];
      if (std::abs(g.n.dot(pd) - g.d) > reach) continue;
      const double u = g.U.dot(pd) - g.u0, v = g.V.dot(pd) - g.v0;
      const double ni = static_cast<double>(g.ni - 1), nj = static_cast<double>(g.nj - 1);
      const double ia = std::max(0.0, std::floor((u - reach) / size)), ib = std::min(ni, std::floor((u + reach) / size));
      const double ja = std::max(0.0, std::floor((v - reach) / size)), jb = std::min(nj, std::floor((v + reach) / size));
      for (double j = ja; j <= jb; ++j) {
        for (double i = ia; i <= ib; ++i) {
          const std::uint32_t k = cells[g.first + static_cast<std::size_t>(j * (ni + 1) + i)];
          if (k == detail::FacadeLayout::kNoPatch) continue;
          // The definition (facade_coverage.hpp), in the patch's own float frame.
          const QueryPatch& q = query[k];
          const Eigen::Vector3f r = p - q.origin;
          if (std::abs(q.normal.dot(r)) > tol) continue;
          if (std::abs(q.u.dot(r)) > q.half_u + tol) continue;
          if (std::abs(q.normal.cross(q.u).dot(r)) > q.half_v + tol) continue;
          on = true;
          if (covered[k].load(std::memory_order_relaxed) == 0) covered[k].store(1, std::memory_order_relaxed);
        }
      }
    }
    return on;
  }

  template <class PointAt>
  CoverageUpdate add(std::size_t n, const PointAt& point_at) {
    CoverageUpdate u;
    u.points = n;
    u.points_on_facade = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, 4096), std::size_t{0},
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t on) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Eigen::Vector3f p = point_at(i);
            if (p.allFinite() && mark(p)) ++on;
          }
          return on;
        },
        std::plus<>());
    // Sum in patch order, so the area is the same at any thread count.
    const std::size_t before = covered_count;
    const double area_before = covered_area;
    recount();
    u.newly_covered = covered_count - before;
    u.newly_covered_area = covered_area - area_before;
    return u;
  }

  void recount() {
    covered_count = 0;
    covered_area = 0;
    for (std::size_t i = 0; i < patches.size(); ++i) {
      if (covered[i].load(std::memory_order_relaxed)) {
        ++covered_count;
        covered_area += patches[i].area;
      }
    }
  }
};

FacadeCoverage::FacadeCoverage(const Scene& scene, FacadeCoverageConfig config)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  Impl& m = *impl_;
  m.config = std::move(config);
  m.size = m.config.patch_size;
  m.tol = static_cast<float>(m.config.tolerance);
  m.reach = m.config.tolerance + 1e-3;
  detail::FacadeLayout layout = detail::build_facade_layout(scene, m.config);
  m.patches = std::move(layout.patches);
  m.facets = std::move(layout.facets);
  m.cells = std::move(layout.cells);
  for (const SceneObject& o : scene.mesh().objects) m.object_ids.push_back(o.id);
  for (const FacadePatch& p : m.patches) m.facade_area += p.area;
  m.covered = std::make_unique<std::atomic<std::uint8_t>[]>(m.patches.size());
  for (std::size_t i = 0; i < m.patches.size(); ++i) m.covered[i].store(0, std::memory_order_relaxed);
  m.build_index();
}

FacadeCoverage::~FacadeCoverage() = default;
FacadeCoverage::FacadeCoverage(FacadeCoverage&&) noexcept = default;
FacadeCoverage& FacadeCoverage::operator=(FacadeCoverage&&) noexcept = default;

CoverageUpdate FacadeCoverage::add(const PointCloud& pts) {
  return impl_->add(pts.size(), [&](std::size_t i) { return pts.point(i); });
}

CoverageUpdate FacadeCoverage::add(const PointCloud& pts, const Pose& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  return impl_->add(pts.size(), [&](std::size_t i) -> Eigen::Vector3f { return R * pts.point(i) + t; });
}

void FacadeCoverage::reset() {
  for (std::size_t i = 0; i < impl_->patches.size(); ++i) impl_->covered[i].store(0, std::memory_order_relaxed);
  impl_->covered_count = 0;
  impl_->covered_area = 0;
}

double FacadeCoverage::facade_area() const noexcept { return impl_->facade_area; }
double FacadeCoverage::covered_area() const noexcept { return impl_->covered_area; }
double FacadeCoverage::covered_fraction() const noexcept {
  return impl_->facade_area > 0 ? impl_->covered_area / impl_->facade_area : 0;
}
std::size_t FacadeCoverage::patch_count() const noexcept { return impl_->patches.size(); }
std::size_t FacadeCoverage::covered_patch_count() const noexcept { return impl_->covered_count; }
const std::vector<FacadePatch>& FacadeCoverage::patches() const noexcept { return impl_->patches; }
bool FacadeCoverage::covered(std::size_t patch) const {
  if (patch >= impl_->patches.size()) {
    throw bad_input("facade coverage: patch " + std::to_string(patch) + " of " +
                    std::to_string(impl_->patches.size()));
  }
  return impl_->covered[patch].load(std::memory_order_relaxed) != 0;
}
const FacadeCoverageConfig& FacadeCoverage::config() const noexcept { return impl_->config; }

std::vector<BuildingCoverage> FacadeCoverage::by_building() const {
  std::vector<BuildingCoverage> out;
  std::vector<std::size_t> slot;  // object -> index in out + 1
  for (std::size_t i = 0; i < impl_->patches.size(); ++i) {
    const FacadePatch& p = impl_->patches[i];
    if (slot.size() <= p.object) slot.resize(p.object + 1, 0);
    if (slot[p.object] == 0) {
      out.push_back({});
      out.back().object = p.object;
      out.back().id = impl_->object_ids[p.object];
      slot[p.object] = out.size();
    }
    BuildingCoverage& b = out[slot[p.object] - 1];
    b.facade_area += p.area;
    ++b.patches;
    if (covered(i)) {
      b.covered_area += p.area;
      ++b.covered_patches;
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.object < b.object; });
  return out;
}

PointCloud FacadeCoverage::uncovered_centres() const {
  PointCloud c;
  c.reserve(impl_->patches.size() - impl_->covered_count, false, true);
  for (std::size_t i = 0; i < impl_->patches.size(); ++i) {
    if (covered(i)) continue;
    const FacadePatch& p = impl_->patches[i];
    c.x.push_back(p.centre.x());
    c.y.push_back(p.centre.y());
    c.z.push_back(p.centre.z());
    c.nx.push_back(p.normal.x());
    c.ny.push_back(p.normal.y());
    c.nz.push_back(p.normal.z());
  }
  return c;
}

}  // namespace vantage::hw
