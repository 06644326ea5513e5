// Shared helpers of the labelling tests: a scratch labelled set with small PNG images, and a
// LabelServer running on a free port in a thread of its own.
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "label_server.h"
#include "manifest.h"
#include "terrafis/terrain/image.h"

namespace terrafis::label::testing {

inline std::string MakeTempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "terrafis-label-XXXXXX").string();
  const char* dir = mkdtemp(pattern.data());
  EXPECT_NE(dir, nullptr);
  return dir != nullptr ? std::string(dir) : std::string();
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// A gray gradient, different per sample so that images are told apart.
inline void WriteImage(const std::string& path, int seed) {
  terrain::Image8 image;
  image.width = 64;
  image.height = 48;
  image.channels = 1;
  image.pixels.resize(64 * 48);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x)
      image.pixels[y * 64 + x] = static_cast<std::uint8_t>((x * 4 + y + seed * 37) % 256);
  }
  std::string error;
  ASSERT_TRUE(terrain::WritePng(image, path, &error)) << error;
}

// A set of `count` samples s01.. with left images, processed images and one feature column.
inline std::string MakeSet(int count, bool processed = true) {
  const std::string dir = MakeTempDir();
  std::filesystem::create_directories(dir + "/images");
  std::filesystem::create_directories(dir + "/processed");
  std::string manifest = "id,left,slope,label_raw,label_processed\n";
  for (int i = 1; i <= count; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "s%02d", i);
    WriteImage(dir + "/images/" + id + "_left.png", i);
    if (processed) WriteImage(dir + "/processed/" + std::string(id) + ".png", 100 + i);
    manifest += std::string(id) + ",images/" + id + "_left.png,0." + std::to_string(i) + ",,\n";
  }
  WriteFile(dir + "/manifest.csv", manifest);
  return dir;
}

class RunningServer {
 public:
  explicit RunningServer(const LabelOptions& options) {
    std::string error;
    server_ = LabelServer::Create(options, &error);
    if (!server_) {
      ADD_FAILURE() << error;
      return;
    }
    if (!server_->Bind(0, &error)) {
      ADD_FAILURE() << error;
      server_.reset();
      return;
    }
    thread_ = std::thread([this] { server_->Run(); });
    // Wait until it answers.
    httplib::Client client = Client();
    for (int i = 0; i < 200; ++i) {
      if (client.Get("/api/state")) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "the server did not answer";
  }
  ~RunningServer() {
    if (server_) {
      server_->Stop();
      thread_.join();
    }
  }
  bool ok() const { return server_ != nullptr; }
  int port() const { return server_->port(); }
  const std::vector<std::string>& order() const { return server_->order(); }
  httplib::Client Client() const {
    httplib::Client client("127.0.0.1", server_->port());
    client.set_connection_timeout(5);
    client.set_read_timeout(10);
    return client;
  }

 private:
  std::unique_ptr<LabelServer> server_;
  std::thread thread_;
};

}  // namespace terrafis::label::testing
