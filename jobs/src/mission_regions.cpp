// The mission asks "which region, and how sure" at every view (issue 9, stage 1: "check
// the topological region"), with the method of `vantage localize` (image histograms and
// WiFi fingerprints fused, jobs/localize_job.hpp). The answer is reported with the true
// region; the pose filter does not use it (the fused pose is far more precise than a
// region), it is the check a robot without GPS would localize by first.
#include "mission_regions.hpp"

#include <filesystem>

#include "localize_job_support.hpp"
#include "vantage/jobs/localize_job.hpp"

namespace vantage::jobs::mission {

struct RegionCheck::Impl {
  std::unique_ptr<RegionLocalizer> localizer;
  std::unique_ptr<localize_detail::SiteRegions> truth;
};

RegionCheck::RegionCheck(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RegionCheck::~RegionCheck() = default;

std::unique_ptr<RegionCheck> RegionCheck::open(Context& ctx) {
  if (ctx.site.map.of_kind(FeatureKind::region).empty()) return nullptr;
  const std::string db_path = (std::filesystem::path(ctx.paths.out) / "regions.db").string();
  if (!std::filesystem::exists(db_path)) {
    ctx.progress(0, 0, 0, "collecting the region references (images and WiFi)");
    LocalizeDbRequest req;
    req.site_path = ctx.request.site;
    req.out_path = db_path;
    req.seed = ctx.request.seed;
    RunOptions run;
    run.cancel = ctx.options.cancel;
    const LocalizeDbResult r = build_localization_db(ctx.engine, req, run);
    if (!r.ok) throw bad_input("the region references could not be collected", {.file = ctx.request.site});
  }
  auto impl = std::make_unique<Impl>();
  localization::LocalizationDb db = localization::read_localization_db(db_path);
  ctx.engine.execute([&] { impl->localizer = std::make_unique<RegionLocalizer>(std::move(db)); });
  impl->truth = std::make_unique<localize_detail::SiteRegions>(ctx.site.map);
  return std::unique_ptr<RegionCheck>(new RegionCheck(std::move(impl)));
}

nlohmann::json RegionCheck::check(Context& ctx) const {
  const hw::RgbImage image = ctx.robot->camera().capture();
  const std::vector<hw::WifiObservation> heard = ctx.robot->wifi().scan();
  const RegionLocalizer::Answer a = impl_->localizer->localize(image, heard);
  const auto& names = impl_->localizer->regions();
  const auto here = ctx.true_position();
  const int truth = here ? impl_->truth->region_at(*here) : -1;
  auto name_of = [&](int i) { return i >= 0 ? nlohmann::json(names[static_cast<std::size_t>(i)]) : nlohmann::json(nullptr); };
  return {{"name", a.name},
          {"probability", a.probability},
          {"true", name_of(truth)},
          {"correct", truth >= 0 && a.region == truth},
          {"image", name_of(a.image.best)},
          {"wifi", name_of(a.wifi.best)}};
}

}  // namespace vantage::jobs::mission
