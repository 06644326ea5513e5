// PNG/JPEG input and output of the simulator's plain image containers (through OpenCV imgcodecs),
// with the checks OpenCV leaves out: truncated files are refused, writes are atomic.
#include "terrafis/terrain/image.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>
#include <vector>

#include "terrafis/terrain/atomic_file.h"

namespace terrafis::terrain {
namespace {

// Twice the largest camera image the simulator supports (PinholeCamera::IsValid).
constexpr std::uint32_t kMaxImageSide = 8192;

// Encodes in memory and writes through the atomic writer: OpenCV's own file output does not report
// a write that fails late (a full disk), and would leave a half-written file behind.
bool WriteAtomically(const cv::Mat& mat, const std::string& path, std::string* error) {
  std::vector<std::uint8_t> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".png", mat, bytes);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    if (error) *error = path + ": cannot write image: PNG encoding failed";
    return false;
  }
  return WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), error);
}

// True when a PNG's chunks run, each whole, from the signature to IEND. libpng inside OpenCV
// rejects most truncations but not all of them (e.g. a file cut after the last IDAT).
// Sets *width / *height from IHDR (the first chunk).
bool IsCompletePng(std::string_view b, std::uint32_t* width, std::uint32_t* height) {
  std::size_t at = 8;
  while (at + 12 <= b.size()) {
    const auto byte = [&](std::size_t i) {
      return static_cast<std::uint32_t>(static_cast<unsigned char>(b[i]));
    };
    const std::uint32_t length =
        byte(at) << 24 | byte(at + 1) << 16 | byte(at + 2) << 8 | byte(at + 3);
    if (length > 0x7FFFFFFFu || length > b.size() - at - 12) return false;
    if (b.substr(at + 4, 4) == "IEND") return true;
    if (b.substr(at + 4, 4) == "IHDR" && length >= 8) {
      *width = byte(at + 8) << 24 | byte(at + 9) << 16 | byte(at + 10) << 8 | byte(at + 11);
      *height = byte(at + 12) << 24 | byte(at + 13) << 16 | byte(at + 14) << 8 | byte(at + 15);
    }
    at += 12 + static_cast<std::size_t>(length);
  }
  return false;
}

// True when a JPEG's marker segments and entropy-coded scans run from SOI to an EOI marker.
// libjpeg only warns about a premature end (and OpenCV then returns the image padded with gray),
// so a truncated JPEG has to be caught here.
// Sets *width / *height from the (last) start-of-frame segment.
bool IsCompleteJpeg(std::string_view b, std::uint32_t* width, std::uint32_t* height) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(b[i]); };
  std::size_t at = 2;  // after SOI
  bool seen_frame = false;
  while (true) {
    // Markers may be preceded by any number of 0xFF fill bytes.
    if (at >= b.size() || byte(at) != 0xFF) return false;
    while (at < b.size() && byte(at) == 0xFF) ++at;
    if (at >= b.size()) return false;
    const unsigned char marker = byte(at++);
    if (marker == 0xD9) return true;                                     // EOI
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    if (at + 2 > b.size()) return false;
    const std::size_t length = std::size_t{byte(at)} << 8 | byte(at + 1);
    if (length < 2 || length > b.size() - at) return false;
    const bool start_of_frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (start_of_frame) {
      // The decoder sizes its image from the first frame header; a second one would let the size
      // checked here differ from the size it allocates.
      if (seen_frame || length < 7) return false;
      seen_frame = true;
      *height = std::uint32_t{byte(at + 3)} << 8 | byte(at + 4);
      *width = std::uint32_t{byte(at + 5)} << 8 | byte(at + 6);
    }
    at += length;
    if (marker != 0xDA) continue;  // SOS: entropy-coded data follows, up to the next marker
    while (true) {
      if (at + 1 >= b.size()) return false;
      if (byte(at) == 0xFF && byte(at + 1) != 0x00 &&
          !(byte(at + 1) >= 0xD0 && byte(at + 1) <= 0xD7))
        break;
      ++at;
    }
  }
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

bool WriteInstanceMaskPng(const LabelImage& labels, PixelClass c, const std::string& path,
                          std::string* error) {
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

bool DecodeImage(std::string_view bytes, const std::string& name, int channels, Image8* image,
                 std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = name + ": " + why;
    return false;
  };
  constexpr std::string_view kPngSignature("\x89PNG\r\n\x1a\n", 8);
  std::uint32_t width = 0, height = 0;
  if (bytes.substr(0, 8) == kPngSignature) {
    if (!IsCompletePng(bytes, &width, &height))
      return fail("truncated or malformed PNG (no complete IEND chunk)");
  } else if (bytes.size() >= 3 && bytes.substr(0, 3) == std::string_view("\xFF\xD8\xFF", 3)) {
    if (!IsCompleteJpeg(bytes, &width, &height))
      return fail("truncated or malformed JPEG (no EOI marker, or two frame headers)");
  } else {
    return fail(bytes.empty() ? "empty file, not an image" : "not a PNG or JPEG image");
  }
  // Checked before decoding: OpenCV would allocate up to 2^30 pixels for what a header claims.
  if (width == 0 || height == 0 || width > kMaxImageSide || height > kMaxImageSide)
    return fail("image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside 1.." + std::to_string(kMaxImageSide) + " pixels a side");
  cv::Mat mat;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    mat = cv::imdecode(raw, channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    mat.release();
  }
  if (mat.empty()) return fail("cannot decode image");
  if (channels == 3) cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
  image->width = mat.cols;
  image->height = mat.rows;
  image->channels = channels == 1 ? 1 : 3;
  image->pixels.assign(mat.data, mat.data + mat.total() * mat.elemSize());
  return true;
}

bool ReadImage(const std::string& path, int channels, Image8* image, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (error) *error = path + ": cannot read image: is a directory";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error) *error = path + ": cannot read image: " + std::strerror(errno);
    return false;
  }
  std::string bytes;
  // Larger than any frame a 4096x4096 camera produces: a bound on the memory a bad path can take.
  constexpr std::size_t kMaxBytes = std::size_t{256} << 20;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    bytes.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > kMaxBytes) {
      if (error) *error = path + ": cannot read image: larger than 256 MiB";
      return false;
    }
  }
  if (in.bad()) {
    if (error) *error = path + ": cannot read image: read error";
    return false;
  }
  return DecodeImage(bytes, path, channels, image, error);
}

}  // namespace terrafis::terrain
