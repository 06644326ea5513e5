// The rule file compiled into the terrafis binary, so that `terrafis demo` runs with no files
// (the definitions are generated at build time by tools/cmake/TerrafisEmbedText.cmake).
#pragma once

namespace terrafis::cli {

extern const char* const kDemoRulesName;  // where the text came from, for messages
extern const char* const kDemoRulesText;

}  // namespace terrafis::cli
