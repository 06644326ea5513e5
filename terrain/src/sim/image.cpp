// PNG/JPEG input and output of the simulator's plain image containers (through OpenCV imgcodecs).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "terrafis/terrain/image.h"

namespace terrafis::terrain {
namespace {

bool WriteAtomically(const cv::Mat& mat, const std::string& path, std::string* error) {
  // The temporary keeps the .png extension so that OpenCV picks the encoder.
  const std::string tmp = path + ".tmp.png";
  bool ok = false;
  try {
    ok = cv::imwrite(tmp, mat);
  } catch (const cv::Exception& e) {
    ok = false;
  }
  if (!ok) {
    std::filesystem::remove(tmp);
    if (error) *error = path + ": cannot write image";
    return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    if (error) *error = path + ": cannot write image: " + ec.message();
    return false;
  }
  return true;
}

}  // namespace

bool WritePng(const Image8& image, const std::string& path, std::string* error) {
  if (image.Empty() || (image.channels != 1 && image.channels != 3)) {
    if (error) *error = path + ": empty image or unsupported channel count";
    return false;
  }
  cv::Mat view(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
               const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat out;
  if (image.channels == 3) {
    cv::cvtColor(view, out, cv::COLOR_RGB2BGR);
  } else {
    out = view;
  }
  return WriteAtomically(out, path, error);
}

bool WriteDepthPng(const DepthImage& depth, const std::string& path, std::string* error) {
  cv::Mat out(depth.height, depth.width, CV_16UC1);
  for (int y = 0; y < depth.height; ++y) {
    auto* row = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < depth.width; ++x) {
      const float d = depth.At(x, y);
      const double mm = std::isfinite(d) ? std::round(d * 1000.0) : 0.0;
      row[x] = static_cast<std::uint16_t>(mm > 65535.0 ? 0.0 : mm);
    }
  }
  return WriteAtomically(out, path, error);
}

bool WriteInstanceMaskPng(const LabelImage& labels, PixelClass c, const std::string& path, std::string* error) {
  cv::Mat out(labels.height, labels.width, CV_16UC1);
  for (int y = 0; y < labels.height; ++y) {
    auto* row = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < labels.width; ++x) {
      const std::uint32_t l = labels.At(x, y);
      const std::uint32_t v = LabelImage::ClassOf(l) == c ? LabelImage::IndexOf(l) + 1 : 0;
      row[x] = static_cast<std::uint16_t>(std::min<std::uint32_t>(v, 65535));
    }
  }
  return WriteAtomically(out, path, error);
}

bool ReadImage(const std::string& path, int channels, Image8* image, std::string* error) {
  cv::Mat mat = cv::imread(path, channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (mat.empty()) {
    if (error) *error = path + ": cannot read image";
    return false;
  }
  if (channels == 3) cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
  image->width = mat.cols;
  image->height = mat.rows;
  image->channels = channels == 1 ? 1 : 3;
  image->pixels.assign(mat.data, mat.data + mat.total() * mat.elemSize());
  return true;
}

}  // namespace terrafis::terrain
