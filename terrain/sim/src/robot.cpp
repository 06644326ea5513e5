// Differential-drive kinematics on the terrain, wheel odometry and IMU models with noise.
#include "terrafis/sim/robot.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace terrafis::terrain {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kSubstep = 0.02;  // s; collision checks and odometry run at 50 Hz

double WrapAngle(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

// Standard normal draw (Box–Muller on the raw engine output, so it is the same everywhere).
double Gauss(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

// Exact motion along a circular arc of length `d` turning by `dth` (a straight line when dth ≈ 0).
void ArcStep(double x, double y, double yaw, double d, double dth, double* nx, double* ny) {
  if (std::abs(dth) < 1e-9) {
    *nx = x + d * std::cos(yaw + 0.5 * dth);
    *ny = y + d * std::sin(yaw + 0.5 * dth);
    return;
  }
  const double r = d / dth;
  *nx = x + r * (std::sin(yaw + dth) - std::sin(yaw));
  *ny = y - r * (std::cos(yaw + dth) - std::cos(yaw));
}

}  // namespace

Robot::Robot(const RobotSpec& spec, const World* world, std::uint64_t seed)
    : spec_(spec), world_(world), rng_(seed * 0xD1B54A32D192ED03ULL + 7) {
  gyro_bias_ = spec_.imu_rate_bias_deg * kDeg;
  Reset(spec_.start_x, spec_.start_y, spec_.start_yaw_deg * kDeg);
}

double Robot::FootprintRadius() const { return 0.5 * std::hypot(spec_.length, spec_.width); }

Pose Robot::Settle(const World& world, const RobotSpec& spec, double x, double y, double yaw) {
  // Wheels at the footprint's corners; the body rests on the plane through their contact heights.
  const double c = std::cos(yaw), s = std::sin(yaw), hl = 0.5 * spec.length, hw = 0.5 * spec.width;
  auto h = [&](double u, double v) {
    return world.SupportHeight(x + c * u - s * v, y + s * u + c * v);
  };
  const double fl = h(hl, hw), fr = h(hl, -hw), rl = h(-hl, hw), rr = h(-hl, -hw);
  Pose p;
  p.x = x;
  p.y = y;
  p.yaw = yaw;
  p.z = 0.25 * (fl + fr + rl + rr);
  p.pitch = std::atan2(0.5 * (fl + fr) - 0.5 * (rl + rr), spec.length);
  p.roll = std::atan2(0.5 * (fl + rl) - 0.5 * (fr + rr), spec.width);
  return p;
}

void Robot::Reset(double x, double y, double yaw) {
  pose_ = Settle(*world_, spec_, x, y, yaw);
  odometry_ = Pose{x, y, 0, yaw, 0, 0};
  imu_ = ImuReading{pose_.roll, pose_.pitch, pose_.yaw, 0, 0, 0};
  applied_ = DriveCommand{};
}

StepResult Robot::Step(const DriveCommand& command, double dt) {
  StepResult result;
  if (!(dt > 0)) return result;
  // Limits: speed and turn rate first, then each wheel's speed.
  const double vmax = spec_.max_speed, wmax = spec_.max_turn_rate_deg * kDeg, b = spec_.wheel_base;
  double v = std::clamp(std::isfinite(command.speed) ? command.speed : 0.0, -vmax, vmax);
  double w = std::clamp(std::isfinite(command.turn_rate) ? command.turn_rate : 0.0, -wmax, wmax);
  double vl = v - 0.5 * w * b, vr = v + 0.5 * w * b;
  // A wheel over its top speed slows both wheels in proportion, keeping the path's curvature.
  const double fastest = std::max(std::abs(vl), std::abs(vr));
  if (fastest > vmax) {
    vl *= vmax / fastest;
    vr *= vmax / fastest;
  }
  applied_ = DriveCommand::FromWheels(vl, vr, b);
  v = applied_.speed;
  w = applied_.turn_rate;

  const Pose before = pose_;
  const int steps = std::max(1, static_cast<int>(std::ceil(dt / kSubstep - 1e-9)));
  const double h = dt / steps;
  const double radius = FootprintRadius();
  for (int k = 0; k < steps && !result.collided; ++k) {
    double nx, ny;
    ArcStep(pose_.x, pose_.y, pose_.yaw, v * h, w * h, &nx, &ny);
    const double nyaw = WrapAngle(pose_.yaw + w * h);
    std::string what;
    if (!world_->Inside(nx, ny, radius)) {
      result.collided = true;
      result.collided_with = "world edge";
      break;
    }
    if (world_->Collides(nx, ny, radius, spec_.ground_clearance, &what)) {
      result.collided = true;
      result.collided_with = what;
      break;
    }
    result.distance += std::hypot(nx - pose_.x, ny - pose_.y);
    pose_.x = nx;
    pose_.y = ny;
    pose_.yaw = nyaw;
    // Odometry: each wheel's travel with a proportional error, integrated the same way.
    const double dl = vl * h * (1 + spec_.odometry_noise * Gauss(rng_));
    const double dr = vr * h * (1 + spec_.odometry_noise * Gauss(rng_));
    const double d = 0.5 * (dl + dr), dth = (dr - dl) / b;
    ArcStep(odometry_.x, odometry_.y, odometry_.yaw, d, dth, &odometry_.x, &odometry_.y);
    odometry_.yaw = WrapAngle(odometry_.yaw + dth);
  }
  if (result.collided) ++collisions_;
  const Pose settled = Settle(*world_, spec_, pose_.x, pose_.y, pose_.yaw);
  pose_ = settled;
  distance_ += result.distance;
  time_ += dt;

  const double sa = spec_.imu_attitude_noise_deg * kDeg, sr = spec_.imu_rate_noise_deg * kDeg;
  imu_.roll = pose_.roll + sa * Gauss(rng_);
  imu_.pitch = pose_.pitch + sa * Gauss(rng_);
  imu_.yaw = WrapAngle(pose_.yaw + sa * Gauss(rng_));
  imu_.roll_rate = (pose_.roll - before.roll) / dt + sr * Gauss(rng_);
  imu_.pitch_rate = (pose_.pitch - before.pitch) / dt + sr * Gauss(rng_);
  imu_.yaw_rate = WrapAngle(pose_.yaw - before.yaw) / dt + gyro_bias_ + sr * Gauss(rng_);
  return result;
}

}  // namespace terrafis::terrain
