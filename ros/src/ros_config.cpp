#include "vantage/ros/ros_config.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>

#include "vantage/engine/error.hpp"

namespace vantage::ros {

void RosConfig::validate() const {
  for (const auto& [name, v] : std::map<std::string, std::string>{
           {"odom_topic", odom_topic}, {"fix_topic", fix_topic}, {"imu_topic", imu_topic},
           {"image_topic", image_topic}, {"wifi_topic", wifi_topic}, {"cloud_topic", cloud_topic},
           {"plan_topic", plan_topic}, {"scan_service", scan_service}, {"move_base_action", move_base_action},
           {"map_frame", map_frame}, {"odom_frame", odom_frame}, {"base_frame", base_frame},
           {"scanner_frame", scanner_frame}})
    if (v.empty()) throw bad_input("ROS config: " + name + " must not be empty");
  for (const auto& [name, v] : std::map<std::string, double>{{"connect_timeout_s", connect_timeout_s},
                                                             {"scan_timeout_s", scan_timeout_s},
                                                             {"sensor_timeout_s", sensor_timeout_s}})
    if (!(v > 0) || !std::isfinite(v)) throw bad_input("ROS config: " + name + " must be > 0 seconds");
  if (!(goal_timeout_s >= 0)) throw bad_input("ROS config: goal_timeout_s must be >= 0 (0: none)");
  if (!(std::abs(datum_lat) <= 90 && std::abs(datum_lon) <= 180)) throw bad_input("ROS config: datum_lon/datum_lat out of range");
  if (!(body.half_width > 0 && body.clearance >= 0 && body.body_height > body.clearance && body.reach > 0))
    throw bad_input("ROS config: robot_half_width and obstacle_reach must be > 0, body_height > clearance >= 0");
  if (!(antenna_height >= 0 && default_gps_sigma > 0 && default_compass_sigma > 0))
    throw bad_input("ROS config: antenna_height must be >= 0 and the default sigmas > 0");
}

MapFrame RosConfig::geodetic_frame(const MapFrame& site) const {
  if (site.crs == MapFrame::Crs::wgs84) return site;
  MapFrame f;
  f.crs = MapFrame::Crs::wgs84;
  f.origin_lon = datum_lon;
  f.origin_lat = datum_lat;
  return f;
}

RosConfig load_ros_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw bad_input("cannot read the ROS config", {.file = path});
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw bad_input(std::string("not JSON: ") + e.what(), {.file = path});
  }
  if (!j.is_object()) throw bad_input("the ROS config must be a JSON object", {.file = path});
  RosConfig c;
  std::map<std::string, std::string*> strings = {
      {"odom_topic", &c.odom_topic},       {"fix_topic", &c.fix_topic},     {"imu_topic", &c.imu_topic},
      {"image_topic", &c.image_topic},     {"wifi_topic", &c.wifi_topic},   {"cloud_topic", &c.cloud_topic},
      {"plan_topic", &c.plan_topic},       {"ground_truth_topic", &c.ground_truth_topic},
      {"scan_service", &c.scan_service},   {"scan_settings_service", &c.scan_settings_service},
      {"move_base_action", &c.move_base_action},
      {"map_frame", &c.map_frame},         {"odom_frame", &c.odom_frame},   {"base_frame", &c.base_frame},
      {"scanner_frame", &c.scanner_frame}};
  std::map<std::string, double*> numbers = {
      {"connect_timeout_s", &c.connect_timeout_s}, {"scan_timeout_s", &c.scan_timeout_s},
      {"sensor_timeout_s", &c.sensor_timeout_s},   {"goal_timeout_s", &c.goal_timeout_s},
      {"datum_lon", &c.datum_lon},                 {"datum_lat", &c.datum_lat},
      {"datum_alt", &c.datum_alt},                 {"antenna_height", &c.antenna_height},
      {"default_gps_sigma", &c.default_gps_sigma}, {"default_compass_sigma", &c.default_compass_sigma},
      {"robot_half_width", &c.body.half_width},    {"clearance", &c.body.clearance},
      {"body_height", &c.body.body_height},        {"obstacle_reach", &c.body.reach}};
  for (const auto& [key, value] : j.items()) {
    const auto bad = [&, k = key](const char* what) { return bad_input("key '" + k + "': " + what, {.file = path}); };
    if (auto s = strings.find(key); s != strings.end()) {
      if (!value.is_string()) throw bad("expected a string");
      *s->second = value.get<std::string>();
    } else if (auto n = numbers.find(key); n != numbers.end()) {
      if (!value.is_number()) throw bad("expected a number");
      *n->second = value.get<double>();
    } else if (key == "send_path") {
      if (!value.is_boolean()) throw bad("expected true or false");
      c.send_path = value.get<bool>();
    } else {
      throw bad("unknown key (see docs/ros.md)");
    }
  }
  try {
    c.validate();
  } catch (const Error& e) {
    throw bad_input(e.detail(), {.file = path});
  }
  return c;
}

}  // namespace vantage::ros
