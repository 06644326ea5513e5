// One way from a stereo pair's files to its assessment (stereo_pair.h).
#include "terrafis/terrain/stereo_pair.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

// Larger than any frame a 4096x4096 camera produces: a bound on the memory a bad path can take.
constexpr std::uintmax_t kMaxImageBytes = std::uintmax_t{256} << 20;

// OpenCV decodes some truncated files without complaint (a JPEG cut short comes back grey at the
// bottom), so PNG and JPEG must end the way their formats say a file ends. DecodeImage checks the
// whole container again; this check gives the short reasons the tools print.
bool CheckComplete(std::string_view bytes, const std::string& path, std::string* error) {
  auto starts = [&](std::string_view magic) { return bytes.substr(0, magic.size()) == magic; };
  if (starts("\x89PNG\r\n\x1a\n")) {
    // The last chunk is IEND: length 0, type, CRC (12 bytes).
    if (bytes.size() < 20 || bytes.substr(bytes.size() - 8, 4) != "IEND") {
      *error = path + ": truncated PNG (no IEND chunk at the end)";
      return false;
    }
  } else if (starts("\xff\xd8")) {
    std::size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == '\0') --end;  // some writers pad with zeros
    if (end < 4 || static_cast<unsigned char>(bytes[end - 2]) != 0xFF ||
        static_cast<unsigned char>(bytes[end - 1]) != 0xD9) {
      *error = path + ": truncated JPEG (no end-of-image marker)";
      return false;
    }
  }
  return true;
}

std::string Size(const Image8& image) {
  return std::to_string(image.width) + "x" + std::to_string(image.height);
}

}  // namespace

bool ReadStereoImageBytes(const std::string& path, std::string* bytes, std::string* error) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) {
    *error = path + ": no such file";
    return false;
  }
  if (fs::is_directory(status)) {
    *error = path + ": is a directory, not an image";
    return false;
  }
  if (!fs::is_regular_file(status)) {
    *error = path + ": not a regular file";
    return false;
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxImageBytes) {
    *error = path + ": larger than 256 MiB, not an image of a camera";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot read (permission denied?)";
    return false;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    *error = path + ": read error";
    return false;
  }
  *bytes = std::move(buffer).str();
  return true;
}

bool DecodeStereoImage(const std::string& bytes, const std::string& path, Image8* image,
                       std::string* error) {
  if (!CheckComplete(bytes, path, error)) return false;
  return DecodeImage(bytes, path, 3, image, error);
}

bool ReadStereoImage(const std::string& path, Image8* image, std::string* error) {
  std::string bytes;
  return ReadStereoImageBytes(path, &bytes, error) && DecodeStereoImage(bytes, path, image, error);
}

std::unique_ptr<StereoPairAssessor> StereoPairAssessor::Create(
    const std::string& calibration_path, const TerrainAssessmentOptions& options,
    const std::string& rules_path, std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    *error = "invalid assessment options: " + why;
    return nullptr;
  }
  std::unique_ptr<StereoPairAssessor> a(new StereoPairAssessor());
  a->calibration_path_ = calibration_path;
  if (!ReadStereoCalibration(calibration_path, &a->calibration_, error)) return nullptr;
  a->assessor_ = TerrainAssessor::Create(a->calibration_, options, rules_path, &why);
  if (!a->assessor_) {
    // The rules' errors name the rules file; what is left is about the calibration.
    const bool calibration = why.rfind("cannot rectify", 0) == 0 ||
                             why.rfind("invalid calibration", 0) == 0 ||
                             why.rfind("the rig resolves", 0) == 0;
    *error = calibration ? calibration_path + ": " + why : why;
    return nullptr;
  }
  return a;
}

bool StereoPairAssessor::CheckPair(const Image8& left, const std::string& left_path,
                                   const Image8& right, const std::string& right_path,
                                   std::string* error) const {
  if (left.width != right.width || left.height != right.height) {
    *error = right_path + ": image is " + Size(right) + " but " + left_path + " is " + Size(left);
    return false;
  }
  const PinholeCamera& camera = calibration_.rig.camera;
  if (left.width != camera.width || left.height != camera.height) {
    *error = left_path + ": image is " + Size(left) + " but calibration " + calibration_path_ +
             " is for " + std::to_string(camera.width) + "x" + std::to_string(camera.height);
    return false;
  }
  return true;
}

bool StereoPairAssessor::SetBodyAttitudeDeg(double pitch_deg, double roll_deg, std::string* error) {
  TerrainAssessmentOptions o = assessor_->options();
  o.body_pitch = pitch_deg * std::numbers::pi / 180.0;
  o.body_roll = roll_deg * std::numbers::pi / 180.0;
  std::string why;
  if (!o.IsValid(&why)) {
    char attitude[96];
    std::snprintf(attitude, sizeof attitude, "body attitude (pitch %g°, roll %g°): ", pitch_deg,
                  roll_deg);
    *error = attitude + why;
    return false;
  }
  assessor_->SetBodyAttitude(o.body_pitch, o.body_roll);
  return true;
}

bool StereoPairAssessor::Assess(const Image8& left, const std::string& left_path,
                                const Image8& right, const std::string& right_path,
                                double pitch_deg, double roll_deg, TerrainAssessment* result,
                                TerrainDebugImages* debug, std::string* error) {
  if (!CheckPair(left, left_path, right, right_path, error)) return false;
  if (!SetBodyAttitudeDeg(pitch_deg, roll_deg, error)) return false;
  std::string why;
  if (!assessor_->Assess(left, right, result, debug, &why)) {
    *error = left_path + ", " + right_path + ": " + why;
    return false;
  }
  return true;
}

bool StereoPairAssessor::AssessFiles(const std::string& left_path, const std::string& right_path,
                                     double pitch_deg, double roll_deg, TerrainAssessment* result,
                                     TerrainDebugImages* debug, std::string* error) {
  Image8 left, right;
  if (!ReadStereoImage(left_path, &left, error) || !ReadStereoImage(right_path, &right, error))
    return false;
  return Assess(left, left_path, right, right_path, pitch_deg, roll_deg, result, debug, error);
}

}  // namespace terrafis::terrain
