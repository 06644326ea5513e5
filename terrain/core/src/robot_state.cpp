// The pose's body-to-world transform and the differential-drive command from wheel speeds.
#include "terrafis/terrain/robot_state.h"

namespace terrafis::terrain {

Eigen::Isometry3d Pose::WorldFromBody() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

DriveCommand DriveCommand::FromWheels(double left, double right, double wheel_base) {
  return {0.5 * (left + right), (right - left) / wheel_base};
}

}  // namespace terrafis::terrain
