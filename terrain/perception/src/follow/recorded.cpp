// Recorded drives for the path follower: frame listing and odometry files (truth.jsonl of
// `terrafis sim render`, or a CSV with x, y, yaw_deg columns).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {

namespace fs = std::filesystem;

namespace {

bool Fail(const std::string& file, int line, const std::string& message, std::string* error) {
  if (error) *error = file + ":" + std::to_string(line) + ": error: " + message;
  return false;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    cell.erase(0, cell.find_first_not_of(" \t\r"));
    cell.erase(cell.find_last_not_of(" \t\r") + 1);
    cells.push_back(cell);
  }
  return cells;
}

}  // namespace

bool LoadOdometry(const std::string& file, std::vector<OdometryRecord>* records,
                  std::string* error) {
  std::ifstream in(file);
  if (!in) {
    if (error) *error = file + ": cannot open";
    return false;
  }
  records->clear();
  constexpr double kDeg = std::numbers::pi / 180;
  const bool jsonl = fs::path(file).extension() == ".jsonl";
  std::string line;
  int number = 0;
  int col_x = -1, col_y = -1, col_yaw = -1, col_time = -1;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    OdometryRecord r;
    if (jsonl) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object()) return Fail(file, number, "not a JSON object", error);
      const auto o = j.find("odometry");
      if (o == j.end() || !o->is_object() || !o->contains("x") || !o->contains("y") ||
          !o->contains("yaw_deg") || !(*o)["x"].is_number() || !(*o)["y"].is_number() ||
          !(*o)["yaw_deg"].is_number())
        return Fail(file, number, "expected \"odometry\": {\"x\", \"y\", \"yaw_deg\"} numbers",
                    error);
      r.odometry.x = (*o)["x"].get<double>();
      r.odometry.y = (*o)["y"].get<double>();
      r.odometry.yaw = (*o)["yaw_deg"].get<double>() * kDeg;
      if (j.contains("time") && j["time"].is_number()) r.time = j["time"].get<double>();
    } else {
      const auto cells = SplitCsv(line);
      if (col_x < 0) {  // the header
        for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
          if (cells[i] == "x") col_x = i;
          if (cells[i] == "y") col_y = i;
          if (cells[i] == "yaw_deg") col_yaw = i;
          if (cells[i] == "time") col_time = i;
        }
        if (col_x < 0 || col_y < 0 || col_yaw < 0)
          return Fail(file, number, "the header must name columns x, y and yaw_deg", error);
        continue;
      }
      auto number_at = [&](int col, double* v) {
        if (col >= static_cast<int>(cells.size())) return false;
        char* end = nullptr;
        *v = std::strtod(cells[col].c_str(), &end);
        return !cells[col].empty() && *end == '\0' && std::isfinite(*v);
      };
      double yaw_deg = 0;
      if (!number_at(col_x, &r.odometry.x) || !number_at(col_y, &r.odometry.y) ||
          !number_at(col_yaw, &yaw_deg) || (col_time >= 0 && !number_at(col_time, &r.time)))
        return Fail(file, number, "expected numbers in the x, y, yaw_deg and time columns", error);
      r.odometry.yaw = yaw_deg * kDeg;
    }
    records->push_back(r);
  }
  if (!jsonl && col_x < 0) return Fail(file, std::max(number, 1), "no header line", error);
  return true;
}

bool ListFrameFiles(const std::string& dir, std::vector<std::string>* files, std::string* error) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (error) *error = dir + ": not a directory";
    return false;
  }
  std::vector<std::string> left, any;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext != ".png" && ext != ".jpg" && ext != ".jpeg") continue;
    any.push_back(entry.path().string());
    if (name.rfind("left_", 0) == 0 && ext == ".png") left.push_back(entry.path().string());
  }
  if (ec) {
    if (error) *error = dir + ": " + ec.message();
    return false;
  }
  *files = left.empty() ? any : left;
  std::sort(files->begin(), files->end());
  if (files->empty()) {
    if (error) *error = dir + ": no frames (.png / .jpg)";
    return false;
  }
  return true;
}

}  // namespace terrafis::terrain
