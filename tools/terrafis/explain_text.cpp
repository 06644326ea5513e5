// The text of one evaluation's explanation (fis::Explain), as `terrafis eval --explain` and
// `terrafis terrain --explain` print it.
#include "explain_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace terrafis::cli {

// A few rows of '#' showing an aggregated output set over the output's range, with a '^' under
// the defuzzified value; enough to see which terms contributed and where the centroid fell.
namespace {

std::string AsciiChart(const std::vector<std::pair<double, double>>& samples, double min,
                       double max, double value, const std::string& indent) {
  constexpr int kWidth = 60;
  constexpr int kHeight = 5;
  std::vector<std::pair<double, double>> sorted = samples;
  std::sort(sorted.begin(), sorted.end());
  const double dx = (max - min) / kWidth;
  std::vector<double> heights(kWidth, 0.0);
  for (int c = 0; c < kWidth; ++c) {
    const double x0 = min + c * dx, x1 = x0 + dx, center = x0 + 0.5 * dx;
    double height = -1.0;
    for (const auto& [x, mu] : sorted) {
      if (x >= x0 && (x < x1 || (c == kWidth - 1 && x <= x1))) height = std::max(height, mu);
    }
    if (height < 0.0) {  // no sample in this column: interpolate between the neighbours
      auto after = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(center, -1.0));
      if (after == sorted.begin()) {
        height = sorted.front().second;
      } else if (after == sorted.end()) {
        height = sorted.back().second;
      } else {
        auto before = after - 1;
        const double t = (center - before->first) / (after->first - before->first);
        height = before->second + t * (after->second - before->second);
      }
    }
    heights[c] = height;
  }
  std::string chart;
  for (int r = kHeight; r >= 1; --r) {
    const double threshold = (r - 0.5) / kHeight;
    const char* label = r == kHeight ? "1" : (r == (kHeight + 1) / 2 ? "0.5" : "");
    chart += fmt::format("{}{:>3} |", indent, label);
    for (int c = 0; c < kWidth; ++c) chart += heights[c] >= threshold ? '#' : ' ';
    chart.erase(chart.find_last_not_of(' ') + 1);  // no trailing blanks
    chart += '\n';
  }
  chart += fmt::format("{}{:>3} +{}\n", indent, "0", std::string(kWidth, '-'));
  std::string under(kWidth + 2, ' ');
  if (std::isfinite(value) && max > min) {
    const int column = std::clamp(static_cast<int>((value - min) / dx), 0, kWidth - 1);
    under[column + 1] = '^';
  }
  const std::string min_label = fmt::format("{}", min), max_label = fmt::format("{}", max);
  under.replace(0, std::min(min_label.size(), under.size()), min_label);
  if (max_label.size() < under.size()) {
    under.replace(under.size() - max_label.size(), max_label.size(), max_label);
  }
  chart += fmt::format("{}    {}\n", indent, under);
  return chart;
}

}  // namespace

std::string FormatExplanation(const fis::Program& program, const fis::Explanation& explanation) {
  const fis::Model& model = program.model();
  std::string out;
  for (const fis::System& system : model.systems) {
    if (!out.empty()) out += '\n';  // a blank line between the systems of a chained file
    out += fmt::format("system {}\n", system.name);
    for (const fis::Explanation::InputDegrees& input : explanation.inputs) {
      if (input.system != system.name) continue;
      out += fmt::format("  input {} = {}\n", input.variable, input.value);
      std::size_t width = 0;
      for (const auto& [term, degree] : input.degrees) width = std::max(width, term.size());
      for (const auto& [term, degree] : input.degrees) {
        out += fmt::format("    {:<{}}  {:.6g}\n", term, width, degree);
      }
    }
    std::string block_shown = "\x01";  // no block yet
    for (const fis::Explanation::FiredRule& rule : explanation.rules) {
      if (rule.system != system.name) continue;
      if (rule.block != block_shown) {
        out +=
            rule.block.empty() ? std::string("  rules\n") : fmt::format("  rules {}\n", rule.block);
        block_shown = rule.block;
      }
      out += fmt::format("    {:<8.6g}  {}\n", rule.degree, rule.text);
    }
    for (const fis::Explanation::OutputSet& output : explanation.outputs) {
      if (output.system != system.name) continue;
      out += fmt::format("  output {} = {}{}\n", output.variable, output.value,
                         output.no_rule_fired ? "  (no rule fired)" : "");
      std::string activations;
      for (const auto& [term, degree] : output.activations) {
        activations += fmt::format("  {} {:.6g}", term, degree);
      }
      out += fmt::format("    activation{}\n", activations);
      const int index = system.FindOutput(output.variable);
      if (!output.samples.empty() && index >= 0) {
        const fis::Variable& variable = system.outputs[index];
        out += fmt::format("    aggregated set on [{}, {}]:\n", variable.min, variable.max);
        out += AsciiChart(output.samples, variable.min, variable.max, output.value, "    ");
      }
    }
  }
  return out;
}

}  // namespace terrafis::cli
