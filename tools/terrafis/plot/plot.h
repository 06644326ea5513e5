// Charts for terrafis drawn with cairo: line charts (membership functions, a tuner's performance
// index over iterations, before/after comparisons) and heat maps (the control surface of a
// two-input system). The image format follows the path's extension: .png or .svg.
//
// Every function writes its file atomically (temporary file, then rename) and returns false with a
// message in `error` on bad data or an unwritable path; none throws.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "terrafis/fis/model.h"

namespace terrafis::plot {

struct Color {
  double r = 0, g = 0, b = 0;  // 0..1
};

// The qualitative palette the charts cycle through (colour-blind friendly, "Tableau 10").
Color PaletteColor(std::size_t index);

struct Series {
  std::string label;  // shown in the legend; empty = not in the legend
  std::vector<double> x, y;
  std::optional<Color> color;  // default: PaletteColor(index of the series)
  bool dashed = false;
  double line_width = 2.0;
  bool markers = false;  // a dot at every point (sparse data such as iterations)
};

struct ChartOptions {
  std::string title;
  std::string x_label, y_label;
  // Axis limits; NaN = from the data.
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
  int width = 900;  // pixels for PNG, points for SVG
  int height = 540;
  bool legend = true;
  bool log_y = false;  // logarithmic y axis (all y must be > 0), e.g. a performance index

  bool IsValid(std::string* why) const;
};

// Line chart of every series over one pair of axes, with the legend to the right of the plot.
bool PlotLines(const std::vector<Series>& series, const ChartOptions& options,
               const std::string& path, std::string* error);

struct HeatmapGrid {
  std::vector<double> x;  // column coordinates, increasing
  std::vector<double> y;  // row coordinates, increasing
  std::vector<double> z;  // z[j * x.size() + i] is the value at (x[i], y[j]); NaN drawn grey
  std::string z_label;    // the colour bar's label
  // Colour scale limits; NaN = from the data.
  double z_min = std::numeric_limits<double>::quiet_NaN();
  double z_max = std::numeric_limits<double>::quiet_NaN();

  bool IsValid(std::string* why) const;
};

// Heat map of `grid` (viridis colour map, bilinear between grid points) with a colour bar.
bool PlotHeatmap(const HeatmapGrid& grid, const ChartOptions& options, const std::string& path,
                 std::string* error);

// The membership function of each term of `variable`, sampled at `samples` points over its
// range (plus the corner points of piecewise-linear terms, so corners are drawn sharp).
std::vector<Series> MembershipSeries(const fis::Variable& variable, int samples = 401);

// Every term of `variable` on one chart; title, axis labels and range default from the variable.
bool PlotMembership(const fis::Variable& variable, const ChartOptions& options,
                    const std::string& path, std::string* error);

// Before/after, e.g. of tuning: `before` dashed and `after` solid, one colour per term. The two
// variables should have the same terms (by name); terms only in one are drawn too.
bool PlotMembershipComparison(const fis::Variable& before, const fis::Variable& after,
                              const ChartOptions& options, const std::string& path,
                              std::string* error);

}  // namespace terrafis::plot
