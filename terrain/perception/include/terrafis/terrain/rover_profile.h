// The rover a terrain verdict is for: what it can drive over, how much room it needs and how steep
// it may climb. The stereo assessment's rock size classes and its separation and slope
// normalisations follow from it, so one rule file judges terrain for rovers of any size.
#pragma once

#include <string>

namespace terrafis::terrain {

struct RoverProfile {
  double clearance = 0.15;       // m under the belly: a rock at least this tall is a hazard
  double wheel_diameter = 0.20;  // m: a rock lower than a fifth of it is rolled over like gravel
  double width = 0.5;            // m: the gap the rover needs between hazards
  double rated_slope_deg = 25;   // the steepest incline the rover is rated for

  // Rocks at least this tall count (small rocks): a fifth of the wheel diameter.
  double SmallRockHeight() const { return 0.2 * wheel_diameter; }
  // Rocks at least this tall are hazards (large rocks): the clearance.
  double HazardHeight() const { return clearance; }
  // The mean gap between rocks that counts as wide open (normalised separation 1): six widths.
  double OpenSeparation() const { return 6 * width; }
  bool IsValid(std::string* why) const;
};

// Reads the `rover` map of a YAML file (OpenCV FileStorage; the same block a stereo calibration
// file may carry):
//   rover:
//     clearance: 0.15
//     wheel_diameter: 0.2
//     width: 0.5
//     rated_slope_deg: 25
// Every field is required; errors name the file and the field.
bool ReadRoverProfile(const std::string& path, RoverProfile* rover, std::string* error);

}  // namespace terrafis::terrain
