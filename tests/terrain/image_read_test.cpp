// Reading PNG and JPEG images (ReadImage): whole files read back, truncated files made here from
// real encoded images are refused with a clear error naming the file, whatever OpenCV's decoders
// would have made of them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "terrafis/terrain/image.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

class ImageRead : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("terrafis_image_read_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteBytes(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  fs::path dir_;
};

// A textured colour test image: gradients plus a deterministic pattern, so that the encoded
// files are many kilobytes and a cut lands inside the compressed data.
cv::Mat TestImage() {
  cv::Mat bgr(120, 160, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<unsigned char>(x * 3 % 256),
                                          static_cast<unsigned char>((y * 7 + x * x) % 256),
                                          static_cast<unsigned char>((x * y) % 256));
  return bgr;
}

std::string Encode(const std::string& ext, const std::vector<int>& params = {}) {
  std::vector<std::uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, TestImage(), bytes, params));
  return {bytes.begin(), bytes.end()};
}

TEST_F(ImageRead, ReadsCompletePngAndJpeg) {
  const std::string png = WriteBytes("whole.png", Encode(".png"));
  Image8 image;
  std::string error;
  ASSERT_TRUE(ReadImage(png, 3, &image, &error)) << error;
  ASSERT_EQ(image.width, 160);
  ASSERT_EQ(image.height, 120);
  // RGB order: the test image's BGR pixel (x*3, ..., x*y) at (x, y) = (10, 5).
  const std::size_t at = (5 * 160 + 10) * 3;
  EXPECT_EQ(image.pixels[at + 0], 50);
  EXPECT_EQ(image.pixels[at + 1], (5 * 7 + 100) % 256);
  EXPECT_EQ(image.pixels[at + 2], 30);
  for (const std::vector<int>& params :
       {std::vector<int>{}, std::vector<int>{cv::IMWRITE_JPEG_PROGRESSIVE, 1},
        std::vector<int>{cv::IMWRITE_JPEG_RST_INTERVAL, 4}}) {
    const std::string jpeg = WriteBytes("whole.jpg", Encode(".jpg", params));
    ASSERT_TRUE(ReadImage(jpeg, 1, &image, &error)) << error;
    EXPECT_EQ(image.channels, 1);
    EXPECT_EQ(image.width, 160);
  }
}

TEST_F(ImageRead, RefusesTruncatedPng) {
  const std::string png = Encode(".png");
  ASSERT_GT(png.size(), 2000u);
  // Cut inside the header, inside the image data, and just before the last byte of IEND.
  for (std::size_t keep : {std::size_t{20}, png.size() / 2, png.size() - 12, png.size() - 1}) {
    SCOPED_TRACE(keep);
    const std::string path = WriteBytes("cut.png", png.substr(0, keep));
    Image8 image;
    std::string error;
    EXPECT_FALSE(ReadImage(path, 3, &image, &error));
    EXPECT_EQ(error, path + ": truncated or malformed PNG (no complete IEND chunk)");
  }
}

TEST_F(ImageRead, RefusesTruncatedJpeg) {
  for (const std::vector<int>& params :
       {std::vector<int>{}, std::vector<int>{cv::IMWRITE_JPEG_PROGRESSIVE, 1}}) {
    const std::string jpeg = Encode(".jpg", params);
    ASSERT_GT(jpeg.size(), 2000u);
    for (std::size_t keep :
         {std::size_t{3}, std::size_t{200}, jpeg.size() / 2, jpeg.size() - 2, jpeg.size() - 1}) {
      SCOPED_TRACE(keep);
      const std::string path = WriteBytes("cut.jpg", jpeg.substr(0, keep));
      Image8 image;
      std::string error;
      EXPECT_FALSE(ReadImage(path, 3, &image, &error));
      EXPECT_EQ(error,
                path + ": truncated or malformed JPEG (no EOI marker, or two frame headers)");
    }
  }
}

TEST_F(ImageRead, RefusesWhatIsNotAnImage) {
  Image8 image;
  std::string error;
  const std::string missing = (dir_ / "none.png").string();
  EXPECT_FALSE(ReadImage(missing, 3, &image, &error));
  EXPECT_EQ(error, missing + ": cannot read image: No such file or directory");
  EXPECT_FALSE(ReadImage(dir_.string(), 3, &image, &error));
  EXPECT_EQ(error, dir_.string() + ": cannot read image: is a directory");
  const std::string empty = WriteBytes("empty.png", "");
  EXPECT_FALSE(ReadImage(empty, 3, &image, &error));
  EXPECT_EQ(error, empty + ": empty file, not an image");
  const std::string text = WriteBytes("text.png", "not an image\n");
  EXPECT_FALSE(ReadImage(text, 3, &image, &error));
  EXPECT_EQ(error, text + ": not a PNG or JPEG image");
  // A header claiming 100000 x 100000 pixels is refused before OpenCV allocates for it.
  const std::string huge = (std::filesystem::path(TERRAFIS_SOURCE_DIR) /
                            "tests/fuzz/regressions/image/huge_dimensions.png")
                               .string();
  EXPECT_FALSE(ReadImage(huge, 3, &image, &error));
  EXPECT_EQ(error, huge + ": image size 100000x100000 is outside 1..8192 pixels a side");
  // A first frame header of 31264 x 8192 and a second of 32 x 24 (found by fuzz_image): the
  // decoder sizes its image from the first, so a file with two is refused before decoding.
  const std::string two_frames = (std::filesystem::path(TERRAFIS_SOURCE_DIR) /
                                  "tests/fuzz/regressions/image/two_frame_headers_oom.jpg")
                                     .string();
  EXPECT_FALSE(ReadImage(two_frames, 3, &image, &error));
  EXPECT_EQ(error,
            two_frames + ": truncated or malformed JPEG (no EOI marker, or two frame headers)");
  // Complete in structure, but the compressed data is garbage: the decoder's refusal comes out.
  std::string png = Encode(".png");
  for (std::size_t i = 100; i < 400; ++i) png[i] = static_cast<char>(i * 31);
  const std::string garbled = WriteBytes("garbled.png", png);
  EXPECT_FALSE(ReadImage(garbled, 3, &image, &error));
  EXPECT_EQ(error, garbled + ": cannot decode image");
}

}  // namespace
}  // namespace terrafis::terrain
