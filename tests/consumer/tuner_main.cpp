// Uses the installed tuner component (built only when it is installed): proves its headers and its
// dependencies (NLopt, nlohmann-json) are found through terrafisConfig.cmake.
#include <terrafis/tuner/tuner.h>

#include <cstdio>
#include <string>

int main() {
  terrafis::tuner::TunerOptions options;
  std::string why;
  std::printf("default tuner options are %s\n", options.IsValid(&why) ? "valid" : why.c_str());
  return 0;
}
