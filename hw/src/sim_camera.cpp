// The omnidirectional camera: a cylindrical panorama ray-cast through the scene with
// per-material colours, a sky, the sun (with cast shadows) and a lighting model driven
// by the time of day and the overcast fraction, so that appearance changes the way the
// seed's histogram localization (section 4.2.4) has to cope with.
#include <png.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sim_random.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/sim_models.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::hw {

namespace {

Eigen::Vector3f base_colour(Material m) {
  switch (m) {
    case Material::ground: return {0.35f, 0.45f, 0.25f};
    case Material::facade: return {0.7f, 0.55f, 0.45f};
    case Material::roof: return {0.4f, 0.3f, 0.3f};
    case Material::concrete: return {0.75f, 0.75f, 0.72f};
    case Material::bark: return {0.35f, 0.25f, 0.15f};
    case Material::foliage: return {0.2f, 0.5f, 0.15f};
    case Material::vehicle: return {0.6f, 0.1f, 0.1f};
    case Material::mesh: return {0.6f, 0.6f, 0.65f};
  }
  return {0.5f, 0.5f, 0.5f};
}

struct Light {
  Eigen::Vector3f sun;  ///< unit, towards the sun
  float day;            ///< 0.05 at night to 1 in daylight
  float overcast;
};

Light light_for(const CameraModel& m) {
  // Sun up at 6 h in the east, highest (65 deg) at noon in the south, down at 18 h.
  const double el = 65 * M_PI / 180 * std::sin(M_PI * (m.time_of_day - 6) / 12);
  const double az = -M_PI * (m.time_of_day - 6) / 12;
  Light l;
  l.sun = Eigen::Vector3f(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  l.day = static_cast<float>(std::clamp((el + 5 * M_PI / 180) / (15 * M_PI / 180), 0.05, 1.0));
  l.overcast = static_cast<float>(m.overcast);
  return l;
}

Eigen::Vector3f sky(const Eigen::Vector3f& d, const Light& l) {
  const float t = std::clamp(d.z(), 0.0f, 1.0f);
  const Eigen::Vector3f clear = (1 - t) * Eigen::Vector3f(0.8f, 0.87f, 0.95f) + t * Eigen::Vector3f(0.27f, 0.5f, 0.86f);
  Eigen::Vector3f c = (1 - l.overcast) * clear + l.overcast * Eigen::Vector3f(0.7f, 0.7f, 0.72f);
  if (l.overcast < 0.5f && d.dot(l.sun) > std::cos(1.5f * static_cast<float>(M_PI) / 180) && l.sun.z() > 0) {
    c = Eigen::Vector3f(1.0f, 0.98f, 0.86f);
  }
  return c * l.day;
}

}  // namespace

RgbImage render_panorama(const Scene& scene, const Pose& T_world_camera, const CameraModel& m) {
  m.validate();
  const Light light = light_for(m);
  RgbImage img;
  img.width = m.width;
  img.height = m.height;
  img.pixels.assign(static_cast<std::size_t>(m.width) * m.height * 3, 0);
  const Eigen::Matrix3f R = T_world_camera.rotation().cast<float>();
  const Eigen::Vector3f origin = T_world_camera.translation().cast<float>();
  tbb::parallel_for(0, m.height, [&](int row) {
    const double el = m.v_max - (m.v_max - m.v_min) * (row + 0.5) / m.height;
    Ray rays[16];
    Hit hits[16];
    for (int c0 = 0; c0 < m.width; c0 += 16) {
      const int n = std::min(16, m.width - c0);
      for (int k = 0; k < n; ++k) {
        // Column 0 looks backwards (camera -x); azimuth decreases to the right.
        const double az = M_PI - 2 * M_PI * (c0 + k + 0.5) / m.width;
        rays[k].origin = origin;
        rays[k].direction = R * Eigen::Vector3f(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        rays[k].tnear = 0.05f;
        rays[k].tfar = 1e4f;
      }
      scene.intersect16(rays, hits, n);
      for (int k = 0; k < n; ++k) {
        Eigen::Vector3f c;
        if (!hits[k].hit()) {
          c = sky(rays[k].direction, light);
        } else {
          const SceneObject& obj = scene.mesh().objects[hits[k].object];
          // Buildings differ a little in tint, as real facades do.
          const float tint = 0.85f + 0.3f * static_cast<float>(detail::mix(hits[k].object) % 1000) / 1000.0f;
          const Eigen::Vector3f base = base_colour(obj.material) * (obj.material == Material::facade ? tint : 1.0f);
          float direct = 0;
          const float ndl = hits[k].normal.dot(light.sun);
          if (ndl > 0 && light.overcast < 1 && light.sun.z() > 0) {
            Ray shadow;
            shadow.origin = origin + rays[k].direction * hits[k].t + hits[k].normal * 0.01f;
            shadow.direction = light.sun;
            shadow.tfar = 1e4f;
            if (!scene.occluded(shadow)) direct = ndl * (1 - light.overcast);
          }
          const float ambient = 0.3f + 0.4f * light.overcast + 0.1f * std::max(0.0f, hits[k].normal.z());
          c = base * (ambient + 0.9f * direct) * light.day;
        }
        std::uint8_t* px = &img.pixels[(static_cast<std::size_t>(row) * m.width + c0 + k) * 3];
        for (int ch = 0; ch < 3; ++ch) {
          px[ch] = static_cast<std::uint8_t>(std::clamp(c[ch] * 255.0f + 0.5f, 0.0f, 255.0f));
        }
      }
    }
  });
  return img;
}

void write_png(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw bad_input("image has no pixels or a wrong pixel count", {.file = path});
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  // Encoded in memory (measured, then written) and put in place by write_file_atomically,
  // which names the file when the disk is full.
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.pixels.data(), 0, nullptr))
    throw bad_input(std::string("cannot encode the PNG: ") + png.message, {.file = path});
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.pixels.data(), 0, nullptr))
    throw bad_input(std::string("cannot encode the PNG: ") + png.message, {.file = path});
  bytes.resize(size);
  write_file_atomically(path, bytes);
}

}  // namespace vantage::hw
