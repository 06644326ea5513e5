// `terrafis convert IN OUT [--from X] [--to Y] [--resolution N]`: converts between .rules, .fll,
// .fis and .fcl (formats by extension unless named), refusing what the target cannot hold.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "command.h"
#include "terrafis/fis/formats.h"

namespace terrafis::cli {
namespace {

class ConvertCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.description(
        "Convert a fuzzy system between .rules, fuzzylite's .fll, MATLAB/Octave .fis and IEC "
        "61131-7 .fcl. A construct the target format cannot hold (several systems, chaining "
        "where the format has none, per-output methods where it has one, an exact "
        "defuzzifier) is refused with an error rather than written differently; the output "
        "file is written atomically and left untouched on error.");
    app.add_option("IN", options_.input_path, "the file to read")->required();
    app.add_option("OUT", options_.output_path, "the file to write")->required();
    app.add_option("--from", options_.from,
                   "format of IN: rules, fll, fis or fcl (default: by "
                   "extension)");
    app.add_option("--to", options_.to,
                   "format of OUT: rules, fll, fis or fcl (default: by "
                   "extension)");
    app.add_option("--resolution", options_.exact_resolution,
                   "write exact integral defuzzifiers with N samples (needed for .fll; .fis and "
                   ".fcl readers assume 100)")
        ->check(CLI::PositiveNumber);
  }

  int Run() override {
    std::string messages;
    const int code = fis::RunConvert(options_, &messages);
    std::fputs(messages.c_str(), stderr);
    return code;
  }

 private:
  fis::ConvertOptions options_;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(ConvertCommand, "convert", "convert between .rules, .fll, .fis and .fcl")

}  // namespace terrafis::cli
