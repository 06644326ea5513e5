// One way from a stereo pair's files to its assessment (Howard et al. 2001), for every caller that
// assesses pairs from files: `terrafis terrain`, the tuner's feature extraction
// (stereo_set_features.h, `terrafis tune` and `terrafis demo` on stereo sets) and the processed
// images `terrafis label` shows the expert. They read the images the same way (colour, RGB, the
// container checked for truncation), read the calibration the same way (ReadStereoCalibration:
// rectified or not), apply the body attitude the same way and run the same assessor, so the
// expert rates exactly what the system measures.
//
// Also the fingerprints the feature cache keys carry: the assessment options and the pipeline's
// code itself (computed at build time), so that a change of either invalidates cached features.
#pragma once

#include <memory>
#include <string>

#include "terrafis/terrain/image.h"
#include "terrafis/terrain/terrain_assessment.h"

namespace terrafis::terrain {

// The bytes of an image file; false with "PATH: reason" (no such file, a directory, unreadable,
// larger than 256 MiB).
bool ReadStereoImageBytes(const std::string& path, std::string* bytes, std::string* error);

// Decodes the bytes of a PNG or JPEG as RGB (channels = 3). A truncated file (a PNG without its
// IEND chunk, a JPEG without its end-of-image marker: OpenCV decodes some of these without
// complaint), an empty one or anything else is refused with "PATH: reason".
bool DecodeStereoImage(const std::string& bytes, const std::string& path, Image8* image,
                       std::string* error);

// ReadStereoImageBytes then DecodeStereoImage.
bool ReadStereoImage(const std::string& path, Image8* image, std::string* error);

// The assessment of stereo pairs taken with one calibration, with one options set.
class StereoPairAssessor {
 public:
  // Reads the calibration with ReadStereoCalibration and makes the assessor; `rules_path` empty =
  // the shipped rules. `options.body_pitch`/`body_roll` are replaced per pair (see Assess). False
  // (nullptr) with an error naming the calibration file.
  static std::unique_ptr<StereoPairAssessor> Create(const std::string& calibration_path,
                                                    const TerrainAssessmentOptions& options,
                                                    const std::string& rules_path,
                                                    std::string* error);

  // One pair from its files, with the body at `pitch_deg`/`roll_deg` from the IMU (degrees, as
  // manifests and the command line give them; 0 = level). Errors name the file(s).
  bool AssessFiles(const std::string& left_path, const std::string& right_path, double pitch_deg,
                   double roll_deg, TerrainAssessment* result, TerrainDebugImages* debug,
                   std::string* error);

  // As AssessFiles, for images decoded by DecodeStereoImage (the tuner decodes the bytes it
  // hashed); the paths name them in errors.
  bool Assess(const Image8& left, const std::string& left_path, const Image8& right,
              const std::string& right_path, double pitch_deg, double roll_deg,
              TerrainAssessment* result, TerrainDebugImages* debug, std::string* error);

  // The parts of Assess, for AssessRigs (one assessor per rig): the images against each other and
  // the calibration, and the body attitude in degrees (checked as the options are).
  bool CheckPair(const Image8& left, const std::string& left_path, const Image8& right,
                 const std::string& right_path, std::string* error) const;
  bool SetBodyAttitudeDeg(double pitch_deg, double roll_deg, std::string* error);

  TerrainAssessor& assessor() { return *assessor_; }
  const StereoCalibration& calibration() const { return calibration_; }
  const std::string& calibration_path() const { return calibration_path_; }

 private:
  StereoPairAssessor() = default;
  std::string calibration_path_;
  StereoCalibration calibration_;
  std::unique_ptr<TerrainAssessor> assessor_;
};

// Every field of the options in a fixed textual form ("%.17g" keeps every double exactly), for
// cache keys: equal texts mean equal options. Defined next to the options'
// fields (src/stereo/options_fingerprint.cpp), where a field added to them must be added too.
std::string AssessmentOptionsFingerprint(const TerrainAssessmentOptions& options);

// SHA-256 (hex) of the stereo pipeline's source code (terrain/perception/src/stereo/, its public
// headers, the image decoding and the feature extraction), computed at build time: any change of
// that code changes it, so caches of extracted features are recomputed without anybody bumping a
// version.
const std::string& StereoPipelineFingerprint();

}  // namespace terrafis::terrain
