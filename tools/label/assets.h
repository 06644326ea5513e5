// The page's files compiled into the binary (generated from tools/label/page/ by
// EmbedAssets.cmake), so that `terrafis label` needs no files and downloads nothing.
#pragma once

#include <string_view>

namespace terrafis::label {

struct Asset {
  std::string_view path;          // "/label.js"
  std::string_view content_type;  // "text/javascript; charset=utf-8"
  std::string_view body;
};

// nullptr when there is no such file.
const Asset* FindAsset(std::string_view path);

}  // namespace terrafis::label
