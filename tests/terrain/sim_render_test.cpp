// Rendering tests of the simulator: determinism, agreement of the written calibration with what is
// rendered, and stereo depth of a rendered plane against the depth buffer.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "terrafis/sim/simulator.h"

namespace terrafis::terrain {
namespace {

Scenario FromYaml(const std::string& text) {
  Scenario s;
  std::string error;
  EXPECT_TRUE(ParseScenario(text, "test.yaml", &s, &error)) << error;
  return s;
}

std::unique_ptr<Simulator> MakeSim(const Scenario& s, std::uint64_t seed, bool truth = true) {
  SimulatorOptions o;
  o.depth = o.labels = truth;
  std::string error;
  auto sim = Simulator::Create(s, seed, o, &error);
  EXPECT_TRUE(sim) << error;
  return sim;
}

TEST(SimRender, SameSeedGivesIdenticalFrames) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(LoadScenario(ResolveScenarioPath("mars_yard"), &s, &error)) << error;
  Frame a, b, c;
  {
    auto sim = MakeSim(s, 7);
    sim->Step({0.3, 0.1}, 0.5);
    ASSERT_TRUE(sim->Render(&a, &error)) << error;
  }
  {
    auto sim = MakeSim(s, 7);
    sim->Step({0.3, 0.1}, 0.5);
    ASSERT_TRUE(sim->Render(&b, &error)) << error;
  }
  {
    auto sim = MakeSim(s, 8);
    sim->Step({0.3, 0.1}, 0.5);
    ASSERT_TRUE(sim->Render(&c, &error)) << error;
  }
  ASSERT_EQ(a.views[0].color.pixels.size(), 640u * 480u * 3u);
  EXPECT_TRUE(a.views[0].color.pixels == b.views[0].color.pixels);
  EXPECT_TRUE(a.views[1].color.pixels == b.views[1].color.pixels);
  EXPECT_TRUE(a.views[0].depth.depth == b.views[0].depth.depth);
  EXPECT_TRUE(a.views[0].labels.labels == b.views[0].labels.labels);
  EXPECT_EQ(FrameTruthJson(a.truth), FrameTruthJson(b.truth));
  // Another seed is another world.
  EXPECT_FALSE(a.views[0].color.pixels == c.views[0].color.pixels);
}

// A yawed box on flat ground. For each image row crossing its vertical edges, and each column
// crossing its bottom edges, the edge projected with the written calibration must fall between the
// last pixel centre outside and the first inside the rendered box: within 0.5 px of the rendered
// boundary.
struct EdgeErrors {
  std::vector<double> errors;
  double MaxAbs() const {
    double m = 0;
    for (double e : errors) m = std::max(m, std::abs(e));
    return m;
  }
  double MeanAbs() const {
    double m = 0;
    for (double e : errors) m += std::abs(e);
    return errors.empty() ? 0 : m / static_cast<double>(errors.size());
  }
};

EdgeErrors MeasureBoxEdges(const std::string& camera_line) {
  const Scenario s = FromYaml(
      "terrain: {size: [30, 30], resolution: 1, hill_amplitude: 0}\n"
      "obstacles:\n  - {type: box, x: 7, y: 0.3, size_x: 1.6, size_y: 2.2, height: 1.0, yaw_deg: "
      "35}\n"
      "backdrop: {enabled: false}\n"
      "robot: {start: [0, 0, 0]}\n" +
      camera_line);
  auto sim = MakeSim(s, 1);
  std::string error;
  Frame f;
  EXPECT_TRUE(sim->Render(&f, &error)) << error;
  const std::string calib =
      (std::filesystem::temp_directory_path() / "terrafis_sim_calib_test.yaml").string();
  EXPECT_TRUE(sim->rig().WriteCalibration(calib, &error)) << error;
  cv::FileStorage fs(calib, cv::FileStorage::READ);
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  // Camera pose from the truth: rvec/tvec map world → camera.
  const Eigen::Isometry3d cw = f.truth.world_from_camera[0].inverse();
  cv::Mat R, rvec, tvec;
  cv::eigen2cv(Eigen::Matrix3d(cw.linear()), R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(cw.translation()), tvec);
  const Obstacle& box = sim->world().obstacles()[0];
  const double c = std::cos(box.yaw), sn = std::sin(box.yaw);
  std::vector<Eigen::Vector2d> corners;
  for (auto [u, v] : {std::pair{1, 1}, {1, -1}, {-1, -1}, {-1, 1}})
    corners.emplace_back(box.center.x() + c * u * box.half_x - sn * v * box.half_y,
                         box.center.y() + sn * u * box.half_x + c * v * box.half_y);
  auto project = [&](const std::vector<cv::Point3d>& pts) {
    std::vector<cv::Point2d> out;
    cv::projectPoints(pts, rvec, tvec, K, D, out);
    return out;
  };
  const LabelImage& L = f.views[0].labels;
  const std::uint32_t box_label = LabelImage::Encode(PixelClass::kObstacle, 0);
  EdgeErrors result;
  // Vertical edges: densely sampled polylines in the image.
  const double z0 = 0.0, z1 = box.base_z + box.height;
  EXPECT_NEAR(box.base_z, 0.0, 1e-12);
  std::vector<std::vector<cv::Point2d>> verticals;
  for (const auto& p : corners) {
    std::vector<cv::Point3d> pts;
    for (int k = 0; k <= 400; ++k) pts.emplace_back(p.x(), p.y(), z0 + (z1 - z0) * k / 400.0);
    verticals.push_back(project(pts));
  }
  auto u_at_row = [](const std::vector<cv::Point2d>& line, double v, double* u) {
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
      const double v0 = line[k].y, v1 = line[k + 1].y;
      if ((v0 - v) * (v1 - v) <= 0 && v0 != v1) {
        *u = line[k].x + (line[k + 1].x - line[k].x) * (v - v0) / (v1 - v0);
        return true;
      }
    }
    return false;
  };
  // Rows strictly between the highest bottom corner and the lowest top corner: both silhouette
  // sides are vertical edges there.
  double row_lo = -1e9, row_hi = 1e9;
  for (const auto& l : verticals) {
    row_lo = std::max(row_lo, std::min(l.front().y, l.back().y));
    row_hi = std::min(row_hi, std::max(l.front().y, l.back().y));
  }
  for (int y = static_cast<int>(std::ceil(row_lo)) + 2;
       y <= static_cast<int>(std::floor(row_hi)) - 2; ++y) {
    double left = 1e9, right = -1e9;
    for (const auto& l : verticals) {
      double u;
      if (u_at_row(l, y, &u)) {
        left = std::min(left, u);
        right = std::max(right, u);
      }
    }
    int first = -1, last = -1;
    for (int x = 0; x < L.width; ++x)
      if (L.At(x, y) == box_label) {
        if (first < 0) first = x;
        last = x;
      }
    if (first <= 0 || last >= L.width - 1) continue;
    result.errors.push_back(left - (first - 0.5));
    result.errors.push_back(right - (last + 0.5));
  }
  // Bottom edges (box meets the flat ground): per column, the nearest (lowest in the image) edge
  // against the lowest box pixel; columns within 3 px of a corner are skipped.
  std::vector<std::vector<cv::Point2d>> bottoms;
  std::vector<double> corner_u;
  for (int e = 0; e < 4; ++e) {
    const auto& a = corners[e];
    const auto& b = corners[(e + 1) % 4];
    std::vector<cv::Point3d> pts;
    for (int k = 0; k <= 400; ++k)
      pts.emplace_back(a.x() + (b.x() - a.x()) * k / 400.0, a.y() + (b.y() - a.y()) * k / 400.0,
                       0.0);
    bottoms.push_back(project(pts));
    corner_u.push_back(bottoms.back().front().x);
  }
  const double umin = *std::min_element(corner_u.begin(), corner_u.end());
  const double umax = *std::max_element(corner_u.begin(), corner_u.end());
  for (int x = static_cast<int>(std::ceil(umin)) + 3; x <= static_cast<int>(std::floor(umax)) - 3;
       ++x) {
    bool near_corner = false;
    for (double u : corner_u) near_corner = near_corner || std::abs(u - x) < 3;
    if (near_corner) continue;
    double v = -1;
    for (const auto& line : bottoms)
      for (std::size_t k = 0; k + 1 < line.size(); ++k)
        if ((line[k].x - x) * (line[k + 1].x - x) <= 0 && line[k].x != line[k + 1].x)
          v = std::max(v, line[k].y + (line[k + 1].y - line[k].y) * (x - line[k].x) /
                                          (line[k + 1].x - line[k].x));
    int lowest = -1;
    for (int y = 0; y < L.height; ++y)
      if (L.At(x, y) == box_label) lowest = y;
    if (lowest < 0 || v < 0) continue;
    result.errors.push_back(v - (lowest + 0.5));
  }
  std::filesystem::remove(calib);
  return result;
}

TEST(SimRender, CalibrationProjectsOntoRenderedEdges) {
  const EdgeErrors e = MeasureBoxEdges(
      "camera: {width: 640, height: 480, hfov_deg: 45, mount_height: 0.6, tilt_deg: 8}\n");
  ASSERT_GT(e.errors.size(), 200u);
  EXPECT_LE(e.MaxAbs(), 0.5 + 1e-3);
  EXPECT_LE(e.MeanAbs(), 0.3);
}

TEST(SimRender, CalibrationWithDistortionProjectsOntoRenderedEdges) {
  // The distorted image is resampled (nearest pixel) from a larger pinhole canvas, which adds up to
  // half a pixel of quantisation: per edge crossing ≤ 1 px, on average within 0.5 px.
  const EdgeErrors e = MeasureBoxEdges(
      "camera: {width: 640, height: 480, hfov_deg: 60, mount_height: 0.6, tilt_deg: 8, k1: -0.25, "
      "k2: 0.08}\n");
  ASSERT_GT(e.errors.size(), 150u);
  EXPECT_LE(e.MaxAbs(), 1.0 + 1e-3);
  EXPECT_LE(e.MeanAbs(), 0.5);
}

TEST(SimRender, StereoDepthOfRenderedPlaneMatchesDepthBuffer) {
  const Scenario s = FromYaml(
      "terrain: {size: [40, 40], resolution: 1, hill_amplitude: 0, material: gravel, "
      "patch_fraction: 0}\n"
      "backdrop: {enabled: false}\n"
      "robot: {start: [-15, 0, 0]}\n"
      "camera: {width: 640, height: 480, hfov_deg: 45, mount_height: 0.8, tilt_deg: 15, baseline: "
      "0.2}\n");
  auto sim = MakeSim(s, 3);
  std::string error;
  Frame f;
  ASSERT_TRUE(sim->Render(&f, &error)) << error;
  cv::Mat left(480, 640, CV_8UC3, f.views[0].color.pixels.data()),
      right(480, 640, CV_8UC3, f.views[1].color.pixels.data());
  cv::Mat gl, gr, disp;
  cv::cvtColor(left, gl, cv::COLOR_RGB2GRAY);
  cv::cvtColor(right, gr, cv::COLOR_RGB2GRAY);
  auto sgbm = cv::StereoSGBM::create(0, 96, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM);
  sgbm->compute(gl, gr, disp);
  const PinholeCamera& cam = sim->rig().camera;
  int used = 0, within5 = 0;
  std::vector<double> rel;
  for (int y = 0; y < 480; y += 2)
    for (int x = 100; x < 640; x += 2) {  // the left 96 columns have no match in the right image
      const double d = disp.at<short>(y, x) / 16.0;
      const float z = f.views[0].depth.At(x, y);
      if (!(d > 0) || !std::isfinite(z) || z < 2 || z > 12) continue;
      const double zs = cam.fx * 0.2 / d;
      const double r = std::abs(zs - z) / z;
      rel.push_back(r);
      ++used;
      if (r < 0.05) ++within5;
    }
  ASSERT_GT(used, 10000);
  std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
  EXPECT_LT(rel[rel.size() / 2], 0.02);
  EXPECT_GT(static_cast<double>(within5) / used, 0.85);
}

}  // namespace
}  // namespace terrafis::terrain
