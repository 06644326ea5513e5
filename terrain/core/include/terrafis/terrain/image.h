// Plain image containers used by the simulator's public API, so that callers need neither OpenCV
// nor GL headers. Rows are stored top-down (row 0 is the top of the picture), pixels interleaved.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace terrafis::terrain {

// 8-bit image with 1 (gray) or 3 (RGB) channels.
struct Image8 {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::uint8_t> pixels;  // width * height * channels, top row first

  bool Empty() const { return pixels.empty(); }
  std::uint8_t* Row(int y) {
    return pixels.data() + static_cast<std::size_t>(y) * width * channels;
  }
  const std::uint8_t* Row(int y) const {
    return pixels.data() + static_cast<std::size_t>(y) * width * channels;
  }
};

// Metric depth along the camera's optical axis (metres); +infinity where the ray hits nothing
// (sky).
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth;
  float At(int x, int y) const { return depth[static_cast<std::size_t>(y) * width + x]; }
};

// What each pixel shows. Rocks and obstacles carry their index in the world's lists.
enum class PixelClass : std::uint8_t {
  kSky = 0,
  kBackdrop = 1,
  kGround = 2,
  kRock = 3,
  kObstacle = 4
};

// Per-pixel object labels: class in the top byte, instance index (0-based) in the low 24 bits.
struct LabelImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint32_t> labels;

  static std::uint32_t Encode(PixelClass c, std::uint32_t index) {
    return (static_cast<std::uint32_t>(c) << 24) | (index & 0xFFFFFFu);
  }
  static PixelClass ClassOf(std::uint32_t label) { return static_cast<PixelClass>(label >> 24); }
  static std::uint32_t IndexOf(std::uint32_t label) { return label & 0xFFFFFFu; }
  std::uint32_t At(int x, int y) const { return labels[static_cast<std::size_t>(y) * width + x]; }
};

// PNG output for frames and masks; false with a reason when the file cannot be written. Writes to a
// temporary name first and renames, so a failed write never leaves a half-written file.
bool WritePng(const Image8& image, const std::string& path, std::string* error);
// 16-bit PNG of depth in millimetres (0 = sky, or farther than 65.535 m), the usual form for depth
// ground truth.
bool WriteDepthPng(const DepthImage& depth, const std::string& path, std::string* error);
// 16-bit PNG mask of one pixel class: instance index + 1 where the label has class `c`, else 0.
bool WriteInstanceMaskPng(const LabelImage& labels, PixelClass c, const std::string& path,
                          std::string* error);
// Reads an 8-bit PNG/JPEG as RGB (channels = 3) or gray (channels = 1). Anything else, and a
// truncated PNG (no IEND chunk) or JPEG (no EOI marker), is refused with "PATH: reason".
bool ReadImage(const std::string& path, int channels, Image8* image, std::string* error);
// As ReadImage, from the file's bytes already in memory; `name` names them in errors.
bool DecodeImage(std::string_view bytes, const std::string& name, int channels, Image8* image,
                 std::string* error);

}  // namespace terrafis::terrain
