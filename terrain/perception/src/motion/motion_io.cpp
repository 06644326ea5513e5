// Input and output around the motion navigator: frame sources (image directories, videos), the
// annotated view of the paper's Fig. 6 (Ravari et al. 2009) and decisions as JSON.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "terrafis/terrain/motion_navigator.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

bool ToImage(const cv::Mat& bgr, Image8* out) {
  if (bgr.empty()) return false;
  cv::Mat rgb;
  if (bgr.channels() == 1)
    cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
  else if (bgr.channels() == 4)
    cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
  else
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U);
  out->width = rgb.cols;
  out->height = rgb.rows;
  out->channels = 3;
  out->pixels.resize(static_cast<std::size_t>(rgb.cols) * rgb.rows * 3);
  for (int y = 0; y < rgb.rows; ++y)
    std::copy_n(rgb.ptr<std::uint8_t>(y), rgb.cols * 3, out->Row(y));
  return true;
}

class DirectorySource : public FrameSource {
 public:
  explicit DirectorySource(std::vector<fs::path> files) : files_(std::move(files)) {}
  bool Next(Image8* frame) override {
    if (next_ >= files_.size()) return false;
    current_ = files_[next_++];
    const cv::Mat image = cv::imread(current_.string(), cv::IMREAD_COLOR);
    if (!ToImage(image, frame)) {
      error_ = current_.string() + ": error: cannot read the image";
      return false;
    }
    if (width_ == 0) {
      width_ = frame->width;
      height_ = frame->height;
    } else if (frame->width != width_ || frame->height != height_) {
      error_ = current_.string() + ": error: frame size " + std::to_string(frame->width) + "x" +
               std::to_string(frame->height) + " differs from the first frame's " +
               std::to_string(width_) + "x" + std::to_string(height_);
      return false;
    }
    return true;
  }
  std::string error() const override { return error_; }
  std::string CurrentName() const override { return current_.filename().string(); }

 private:
  std::vector<fs::path> files_;
  std::size_t next_ = 0;
  fs::path current_;
  std::string error_;
  int width_ = 0, height_ = 0;
};

class VideoSource : public FrameSource {
 public:
  explicit VideoSource(std::unique_ptr<cv::VideoCapture> capture) : capture_(std::move(capture)) {}
  bool Next(Image8* frame) override {
    cv::Mat image;
    if (!capture_->read(image) || image.empty()) return false;
    ++index_;
    return ToImage(image, frame);
  }
  std::string error() const override { return ""; }
  std::string CurrentName() const override { return "frame " + std::to_string(index_ - 1); }

 private:
  std::unique_ptr<cv::VideoCapture> capture_;
  int index_ = 0;
};

bool IsImageName(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".ppm" ||
         ext == ".pgm";
}

cv::Scalar ScoreColour(double score) {  // RGB
  if (!std::isfinite(score)) return {160, 160, 160};
  if (score >= 2.0 / 3.0) return {0, 210, 0};
  if (score >= 1.0 / 3.0) return {255, 150, 0};
  return {235, 0, 0};
}

void Label(cv::Mat& image, const std::string& text, cv::Point at, double scale = 0.5) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255}, 1, cv::LINE_AA);
}

std::string Fixed(double v, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

}  // namespace

std::unique_ptr<FrameSource> FrameSource::Open(const std::string& path, std::string* error) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<fs::path> all, left;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (!entry.is_regular_file() || !IsImageName(entry.path())) continue;
      all.push_back(entry.path());
      if (entry.path().filename().string().rfind("left_", 0) == 0) left.push_back(entry.path());
    }
    std::vector<fs::path>& files = left.empty() ? all : left;
    if (files.empty()) {
      if (error) *error = path + ": error: no images (.png, .jpg, .bmp, .ppm) in the directory";
      return nullptr;
    }
    std::sort(files.begin(), files.end());
    return std::make_unique<DirectorySource>(std::move(files));
  }
  if (!fs::is_regular_file(path, ec)) {
    if (error) *error = path + ": error: no such directory or video file";
    return nullptr;
  }
  auto capture = std::make_unique<cv::VideoCapture>();
  bool opened = false;
  // OpenCV's back ends log every failed attempt on stderr; the one message that matters is ours.
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    opened = capture->open(path);
  } catch (const cv::Exception&) {
    opened = false;
  }
  cv::utils::logging::setLogLevel(level);
  if (!opened) {
    if (error) *error = path + ": error: cannot open as a video";
    return nullptr;
  }
  return std::make_unique<VideoSource>(std::move(capture));
}

Image8 AnnotateMotionFrame(const Image8& frame, const MotionStep& step,
                           const std::vector<MotionFeature>& features) {
  cv::Mat image;
  if (frame.channels == 1) {
    const cv::Mat gray(frame.height, frame.width, CV_8UC1,
                       const_cast<std::uint8_t*>(frame.pixels.data()));
    cv::cvtColor(gray, image, cv::COLOR_GRAY2RGB);
  } else {
    image =
        cv::Mat(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.pixels.data()))
            .clone();
  }
  const int w = image.cols, h = image.rows;
  for (int c = 1; c < 3; ++c)
    cv::line(image, {c * w / 3, 0}, {c * w / 3, h - 1}, {255, 255, 255}, 1, cv::LINE_AA);
  for (const MotionFeature& f : features) {
    if (f.remembered) continue;
    const cv::Scalar colour = ScoreColour(f.score);
    const cv::Point2d from(f.first_x, f.first_y), to(f.x, f.y);
    if (std::hypot(to.x - from.x, to.y - from.y) < 2) {
      cv::circle(image, to, 2, colour, -1, cv::LINE_AA);
    } else {
      cv::arrowedLine(image, from, to, colour, 1, cv::LINE_AA, 0, 0.3);
    }
  }
  const char* names[3] = {"S_L", "S_M", "S_R"};
  for (int c = 0; c < 3; ++c)
    Label(image,
          std::string(names[c]) + " " + Fixed(step.column_score[c], 2) + " (" +
              std::to_string(step.column_count[c]) + ")",
          {c * w / 3 + 8, 20});
  std::string bottom = "rotation " + std::string(step.rotation_deg >= 0 ? "+" : "") +
                       Fixed(step.rotation_deg, 2) + " deg";
  if (step.rotation_deg < 0)
    bottom += " (left)";
  else if (step.rotation_deg > 0)
    bottom += " (right)";
  if (step.initialising) bottom = "initialising";
  if (step.discounted) bottom += "  [IMU: tilting, frame discounted]";
  if (step.remembered > 0) bottom += "  memory " + std::to_string(step.remembered);
  Label(image, "frame " + std::to_string(step.frame) + "  " + bottom, {8, h - 10});
  Image8 out;
  out.width = w;
  out.height = h;
  out.channels = 3;
  out.pixels.assign(image.data, image.data + static_cast<std::size_t>(w) * h * 3);
  return out;
}

bool ReadMotionSensors(const std::string& truth_jsonl, std::vector<MotionSensors>* sensors,
                       std::string* error) {
  std::ifstream in(truth_jsonl);
  if (!in) {
    if (error) *error = truth_jsonl + ": error: cannot open";
    return false;
  }
  sensors->clear();
  constexpr double kDeg = M_PI / 180.0;
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      MotionSensors s;
      s.time = j.at("time").get<double>();
      const nlohmann::json& imu = j.at("imu");
      s.has_imu = true;
      s.pitch = imu.at("pitch_deg").get<double>() * kDeg;
      s.roll = imu.at("roll_deg").get<double>() * kDeg;
      s.pitch_rate = imu.at("pitch_rate_dps").get<double>() * kDeg;
      s.roll_rate = imu.at("roll_rate_dps").get<double>() * kDeg;
      const nlohmann::json& odo = j.at("odometry");
      s.has_odometry = true;
      s.x = odo.at("x").get<double>();
      s.y = odo.at("y").get<double>();
      s.yaw = odo.at("yaw_deg").get<double>() * kDeg;
      sensors->push_back(s);
    } catch (const nlohmann::json::exception& e) {
      if (error)
        *error = truth_jsonl + ":" + std::to_string(line_number) +
                 ": error: not a frame truth record (" + e.what() + ")";
      return false;
    }
  }
  return true;
}

std::string MotionStepJson(const MotionStep& step, const std::vector<MotionFeature>* features) {
  nlohmann::json j;
  j["frame"] = step.frame;
  j["decided"] = step.decided;
  j["initialising"] = step.initialising;
  j["discounted"] = step.discounted;
  j["redetected"] = step.redetected;
  j["tracks"] = step.tracks;
  j["remembered"] = step.remembered;
  j["S_L"] = step.column_score[0];
  j["S_M"] = step.column_score[1];
  j["S_R"] = step.column_score[2];
  j["counts"] = step.column_count;
  j["rotation_deg"] = step.rotation_deg;
  j["tie_broken"] = step.tie_broken;
  if (features) {
    nlohmann::json list = nlohmann::json::array();
    for (const MotionFeature& f : *features) {
      nlohmann::json one = {
          {"id", f.id}, {"x", f.x},     {"y", f.y},           {"age", f.age},
          {"dv", f.dv}, {"v_y", f.v_y}, {"column", f.column}, {"remembered", f.remembered}};
      one["score"] = std::isfinite(f.score) ? nlohmann::json(f.score) : nlohmann::json(nullptr);
      list.push_back(one);
    }
    j["features"] = list;
  }
  return j.dump();
}

}  // namespace terrafis::terrain
