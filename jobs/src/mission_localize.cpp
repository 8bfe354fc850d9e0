#include "mission_localize.hpp"

#include <cmath>

namespace vantage::jobs::mission {

namespace loc = vantage::localization;

namespace {

loc::OdometrySample sample_of(const hw::OdometryReading& r) { return {r.x, r.y, r.heading, r.time}; }

nlohmann::json sample_json(const loc::OdometrySample& s) {
  return nlohmann::json::array({s.x, s.y, s.heading, s.time});
}
loc::OdometrySample sample_from(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>(), j.at(3).get<double>()};
}

}  // namespace

Localizer::Localizer(hw::Robot& robot, const loc::PlanarPose& start, double sigma_xy,
                     double sigma_heading)
    : robot_(robot) {
  const Eigen::Vector3d sd(sigma_xy, sigma_xy, sigma_heading);
  filter_ = std::make_unique<loc::PoseFilter>(loc::PoseFilterConfig{}, start,
                                              Eigen::Matrix3d(sd.cwiseAbs2().asDiagonal()),
                                              robot.time());
  filter_->add_odometry(sample_of(robot_.odometry().read()));
}

Localizer::~Localizer() = default;

void Localizer::on_control_step() {
  filter_->add_odometry(sample_of(robot_.odometry().read()));
  if (robot_.time() - last_absolute_ >= 1.0) read_absolute_sensors();
}

void Localizer::read_absolute_sensors() {
  filter_->add_odometry(sample_of(robot_.odometry().read()));
  last_absolute_ = robot_.time();
  const auto fix = robot_.gps().read();
  ground_fix_.reset();
  if (fix) {
    filter_->update_gps({fix->x, fix->y, fix->sigma, fix->time});
    ground_fix_ = fix->z - robot_.gps().antenna_height();
  }
  const hw::CompassReading c = robot_.compass().read();
  filter_->update_compass({c.heading, c.sigma, c.time});
}

loc::PoseEstimate Localizer::estimate() const { return filter_->estimate(); }

loc::ScanPoseEstimate Localizer::scan_pose() const {
  // The map has no terrain. The ground's height comes from the GPS fix read before the
  // scan, else it is taken at z = 0, within the ground's undulation. Either way the
  // prior is stated loosely (0.3 m): registration ties the scans' heights together
  // through the ground they share, to millimetres, and the priors only set the datum,
  // at their mean. With z = 0 alone the scans' heights were right to 6 mm of one another
  // and 1.5 cm off together (the quad, seed 1); with each fix's own sigma (4-10 cm) the
  // priors pulled them 1.8 cm apart. The scanner levels itself (a dual-axis compensator,
  // as survey scanners have; the simulator's is exact), so roll and pitch are known to
  // 1 mrad.
  return loc::scan_pose(filter_->estimate(),
                        {.mount_height = robot_.scanner().mount_height(),
                         .ground_z = ground_fix_.value_or(0.0), .z_sigma = 0.3,
                         .roll_sigma = 1e-3, .pitch_sigma = 1e-3});
}

void Localizer::mark_scan(std::int64_t scan_id) {
  marks_[std::to_string(scan_id)] = sample_json(sample_of(robot_.odometry().read()));
}

bool Localizer::add_registration(std::int64_t scan_id, const Pose& T_world_scan,
                                 const PoseCovariance& covariance) {
  const std::string key = std::to_string(scan_id);
  if (!marks_.contains(key)) return false;
  const loc::OdometrySample at_scan = sample_from(marks_.at(key));
  marks_.erase(key);
  const loc::OdometrySample now = sample_of(robot_.odometry().read());
  filter_->add_odometry(now);
  loc::PlanarPoseMeasurement m =
      loc::planar_measurement(T_world_scan, covariance, robot_.scanner().mount_height(), now.time);
  // Carry the scan's pose to the present along the odometry increment since the scan,
  // with the increment's noise (the filter's odometry model, 2 sigma) added to R.
  const loc::OdometryIncrement inc = loc::odometry_increment(at_scan, now);
  const double c = std::cos(m.pose.heading), s = std::sin(m.pose.heading);
  m.pose.x += c * inc.dx - s * inc.dy;
  m.pose.y += s * inc.dx + c * inc.dy;
  m.pose.heading = loc::wrap_angle(m.pose.heading + inc.dheading);
  const double d = std::hypot(inc.dx, inc.dy);
  const auto& odo = filter_->config().odometry;
  const double along = 2 * (odo.scale_sigma * d + odo.distance_noise * std::sqrt(d));
  const double heading = 2 * (odo.drift_sigma * d + odo.heading_noise * std::sqrt(d) +
                              odo.turn_noise * std::sqrt(std::abs(inc.dheading)));
  const double across = along + d * heading;
  m.covariance += Eigen::Vector3d(across * across, across * across, heading * heading).asDiagonal();
  return filter_->update_pose(m).accepted;
}

bool Localizer::add_pose_fix(const loc::PlanarPose& pose, const Eigen::Matrix3d& covariance, bool reset) {
  const loc::OdometrySample now = sample_of(robot_.odometry().read());
  filter_->add_odometry(now);
  if (filter_->update_pose({pose, covariance, now.time}).accepted) return true;
  if (!reset) return false;
  loc::PoseFilter::Snapshot snap = filter_->snapshot();
  snap.state[0] = pose.x;
  snap.state[1] = pose.y;
  snap.state[2] = pose.heading;
  snap.covariance.topRows<3>().setZero();
  snap.covariance.leftCols<3>().setZero();
  snap.covariance.topLeftCorner<3, 3>() = 0.5 * (covariance + covariance.transpose());
  filter_->restore(snap);
  return true;
}

FilterState Localizer::save() const {
  const loc::PoseFilter::Snapshot snap = filter_->snapshot();
  FilterState f;
  const loc::PoseEstimate e = filter_->estimate();
  f.x = e.x;
  f.y = e.y;
  f.heading = e.heading;
  f.time = e.time;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) f.covariance.push_back(e.covariance(r, c));
  f.extra = {{"snapshot", loc::snapshot_to_numbers(snap)},
             {"last_absolute", last_absolute_},
             {"marks", marks_}};
  if (ground_fix_) f.extra["ground_z"] = *ground_fix_;
  return f;
}

void Localizer::load(const FilterState& f) {
  // Read by the checkpoint's convention (mission_state.hpp): null is NaN, and a damaged
  // value is a BadInput naming it. The marks are kept with NaN for null, as written.
  const CheckpointValue extra(f.extra, "filter.extra");
  std::vector<double> snapshot;
  for (const CheckpointValue& x : extra["snapshot"].elements()) snapshot.push_back(x.number());
  filter_->restore(loc::snapshot_from_numbers(snapshot));
  last_absolute_ = extra["last_absolute"].number();
  ground_fix_.reset();
  if (extra.has("ground_z")) ground_fix_ = extra["ground_z"].number();
  const CheckpointValue marks = extra["marks"];
  marks.require_object();
  marks_ = nlohmann::json::object();
  for (const auto& [id, m] : marks.json().items()) {
    const CheckpointValue sample(m, marks.path() + "." + id);
    if (sample.elements().size() != 4) sample.damaged("must be 4 numbers (x, y, heading, time)");
    marks_[id] = nlohmann::json::array({sample[std::size_t{0}].number(), sample[1].number(), sample[2].number(),
                                        sample[3].number()});
  }
}

}  // namespace vantage::jobs::mission
