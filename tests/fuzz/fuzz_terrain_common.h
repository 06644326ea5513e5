// The bodies of the libFuzzer targets for terrain's readers (the calibration reader and the image
// reader), shared with the regression test tests/terrain/fuzz_regression_terrain_test.cpp. Each
// also checks what the reader promises of what it accepts, and traps when that is broken, so the
// fuzzer finds validation gaps as well as crashes.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"

namespace terrafis::fuzz {

inline void FuzzCalibration(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  terrain::CameraRig rig;
  std::string error;
  if (!terrain::ParseCalibration(text, "fuzz.yaml", &rig, &error)) {
    if (error.rfind("fuzz.yaml", 0) != 0) __builtin_trap();
    return;
  }
  const terrain::PinholeCamera& c = rig.camera;
  if (!c.IsValid(nullptr)) __builtin_trap();
  for (double v : {c.fx, c.fy, c.cx, c.cy, c.k1, c.k2, c.p1, c.p2, c.k3, rig.baseline,
                   rig.mount_height, rig.mount_forward, rig.tilt_deg})
    if (!std::isfinite(v)) __builtin_trap();
  // What a user of the rig does with it first: rays through the corners, projections, the mount.
  for (double u : {0.0, c.width - 1.0})
    for (double v : {0.0, c.height - 1.0}) {
      Eigen::Vector2d pixel;
      (void)c.Project(c.PixelRay(u, v), &pixel);
    }
  (void)rig.BodyFromCamera(0);
  (void)rig.BodyFromCamera(1);
}

inline void FuzzImage(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (int channels : {1, 3}) {
    terrain::Image8 image;
    std::string error;
    if (!terrain::DecodeImage(bytes, "fuzz.img", channels, &image, &error)) {
      if (error.rfind("fuzz.img: ", 0) != 0) __builtin_trap();
      continue;
    }
    if (image.width <= 0 || image.height <= 0 || image.channels != channels ||
        image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * channels)
      __builtin_trap();
  }
}

}  // namespace terrafis::fuzz
