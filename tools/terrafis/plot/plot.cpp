// Line charts and heat maps drawn with cairo (see plot.h). Drawing is written once against a
// cairo context; the surface (image for PNG, SVG for SVG) is picked from the path's extension and
// the bytes are written to a temporary file that is renamed over the target.
#include "plot/plot.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>

#include "terrafis/fis/atomic_file.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::plot {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kFont = "DejaVu Sans";

enum class Format { kPng, kSvg };

bool FormatOf(const std::string& path, Format* format, std::string* error) {
  auto ends_with = [&](const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    if (path.size() < n) return false;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::tolower(static_cast<unsigned char>(path[path.size() - n + i])) != suffix[i]) {
        return false;
      }
    }
    return true;
  };
  if (ends_with(".png")) {
    *format = Format::kPng;
  } else if (ends_with(".svg")) {
    *format = Format::kSvg;
  } else {
    *error = path + ": error: unknown image format (use a .png or .svg file name)";
    return false;
  }
  return true;
}

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// Runs `draw` on a surface of the path's format and writes the result to `path`.
bool Render(const std::string& path, int width, int height,
            const std::function<void(cairo_t*)>& draw, std::string* error) {
  Format format;
  if (!FormatOf(path, &format, error)) return false;
  std::string bytes;
  cairo_surface_t* surface =
      format == Format::kPng
          ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height)
          : cairo_svg_surface_create_for_stream(AppendToString, &bytes, width, height);
  cairo_t* cr = cairo_create(surface);
  draw(cr);
  cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  if (status == CAIRO_STATUS_SUCCESS && format == Format::kPng) {
    status = cairo_surface_write_to_png_stream(surface, AppendToString, &bytes);
  }
  cairo_surface_finish(surface);  // an SVG surface writes its last bytes here
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    *error = path + ": error: drawing failed: " + cairo_status_to_string(status);
    return false;
  }
  std::string why;
  if (!fis::WriteFileAtomically(path, bytes, &why)) {
    *error = "error: cannot write '" + path + "': " + why;
    return false;
  }
  return true;
}

void SetColor(cairo_t* cr, Color c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void SetFont(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double TextWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

// Draws `text` with its anchor at (x, y): `halign` 0 = left, 0.5 = centre, 1 = right; `valign`
// 0 = top, 0.5 = middle, 1 = baseline. `angle` rotates about the anchor (radians).
void DrawText(cairo_t* cr, const std::string& text, double x, double y, double halign,
              double valign, double angle = 0.0) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_font_extents_t font;
  cairo_font_extents(cr, &font);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  const double dy = valign >= 1.0 ? 0.0 : font.ascent * (1.0 - valign) - font.descent * valign;
  cairo_move_to(cr, -extents.x_advance * halign, dy);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

// Axis ticks at 1, 2 or 5 times a power of ten, about `target` of them over [min, max].
double NiceStep(double span, int target) {
  const double raw = span / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * magnitude >= raw) return m * magnitude;
  }
  return 10.0 * magnitude;
}

std::vector<double> Ticks(double min, double max, int target) {
  std::vector<double> ticks;
  const double step = NiceStep(max - min, target);
  const double first = std::ceil(min / step - 1e-9) * step;
  for (double t = first; t <= max + step * 1e-9; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);  // no "-0"
    if (ticks.size() > 100) break;
  }
  return ticks;
}

std::vector<double> LogTicks(double min, double max) {
  std::vector<double> ticks;
  for (double e = std::floor(std::log10(min)); e <= std::ceil(std::log10(max)); e += 1.0) {
    const double t = std::pow(10.0, e);
    if (t >= min * (1 - 1e-9) && t <= max * (1 + 1e-9)) ticks.push_back(t);
  }
  return ticks;
}

std::string TickLabel(double value, double step) {
  if (value != 0.0 && (std::abs(value) >= 1e6 || std::abs(value) < 1e-4)) {
    return fmt::format("{:g}", value);
  }
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 10);
  std::string label = fmt::format("{:.{}f}", value, decimals);
  // 2.5 steps need one more digit than their power of ten says.
  if (decimals < 10 && std::abs(std::round(value / step) * step - std::stod(label)) > step * 1e-6) {
    label = fmt::format("{:.{}f}", value, decimals + 1);
  }
  return label;
}

struct Range {
  double min = kNaN, max = kNaN;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    if (!(v >= min)) min = v;
    if (!(v <= max)) max = v;
  }
  bool valid() const { return std::isfinite(min) && std::isfinite(max); }
};

// Fills limits the caller left open from the data, widening to whole ticks so that the axis ends
// on labelled values, and widens empty ranges.
void ResolveRange(double option_min, double option_max, Range data, bool log, double* min,
                  double* max) {
  if (!data.valid()) data = {log ? 1.0 : 0.0, log ? 10.0 : 1.0};
  *min = std::isnan(option_min) ? data.min : option_min;
  *max = std::isnan(option_max) ? data.max : option_max;
  if (log) {
    if (!(*min > 0)) *min = 1e-12;
    if (!(*max > *min)) *max = *min * 10;
    if (std::isnan(option_min)) *min = std::pow(10.0, std::floor(std::log10(*min)));
    if (std::isnan(option_max)) *max = std::pow(10.0, std::ceil(std::log10(*max)));
    return;
  }
  if (*max <= *min) {
    const double pad = *min == 0 ? 1.0 : std::abs(*min) * 0.1;
    if (std::isnan(option_min)) *min -= pad;
    if (std::isnan(option_max) || *max <= *min) *max = *min + 2 * pad;
  }
  const double step = NiceStep(*max - *min, 6);
  if (std::isnan(option_min)) *min = std::floor(*min / step + 1e-9) * step;
  if (std::isnan(option_max)) *max = std::ceil(*max / step - 1e-9) * step;
}

// The plot area and the mapping from data to device coordinates.
struct Frame {
  double left = 0, top = 0, right = 0, bottom = 0;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  bool log_y = false;

  double X(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double Y(double y) const {
    if (log_y) {
      const double t =
          (std::log10(y) - std::log10(y_min)) / (std::log10(y_max) - std::log10(y_min));
      return bottom - t * (bottom - top);
    }
    return bottom - (y - y_min) / (y_max - y_min) * (bottom - top);
  }
};

const Color kInk{0.15, 0.15, 0.15};
const Color kGrid{0.88, 0.88, 0.88};

constexpr double kTickFont = 12.0;
constexpr double kLabelFont = 13.0;
constexpr double kTitleFont = 15.0;

double TickLabelWidth(cairo_t* cr, const std::vector<double>& ticks, double step) {
  SetFont(cr, kTickFont);
  double width = 0;
  for (double t : ticks) width = std::max(width, TextWidth(cr, TickLabel(t, step)));
  return width;
}

// Title, grid lines, tick labels, axis labels and the frame around the plot area.
void DrawAxes(cairo_t* cr, const Frame& f, const ChartOptions& options, int width) {
  const std::vector<double> x_ticks = Ticks(f.x_min, f.x_max, 7);
  const double x_step = NiceStep(f.x_max - f.x_min, 7);
  const std::vector<double> y_ticks =
      f.log_y ? LogTicks(f.y_min, f.y_max) : Ticks(f.y_min, f.y_max, 6);
  const double y_step = NiceStep(f.y_max - f.y_min, 6);

  cairo_set_line_width(cr, 1.0);
  SetColor(cr, kGrid);
  for (double t : x_ticks) {
    const double x = std::round(f.X(t)) + 0.5;
    cairo_move_to(cr, x, f.top);
    cairo_line_to(cr, x, f.bottom);
  }
  for (double t : y_ticks) {
    const double y = std::round(f.Y(t)) + 0.5;
    cairo_move_to(cr, f.left, y);
    cairo_line_to(cr, f.right, y);
  }
  cairo_stroke(cr);

  SetColor(cr, kInk);
  SetFont(cr, kTickFont);
  for (double t : x_ticks) {
    const double x = std::round(f.X(t)) + 0.5;
    cairo_move_to(cr, x, f.bottom);
    cairo_line_to(cr, x, f.bottom + 5);
    cairo_stroke(cr);
    DrawText(cr, TickLabel(t, x_step), x, f.bottom + 8, 0.5, 0.0);
  }
  for (double t : y_ticks) {
    const double y = std::round(f.Y(t)) + 0.5;
    cairo_move_to(cr, f.left - 5, y);
    cairo_line_to(cr, f.left, y);
    cairo_stroke(cr);
    DrawText(cr, f.log_y ? fmt::format("{:g}", t) : TickLabel(t, y_step), f.left - 8, y, 1.0, 0.5);
  }
  cairo_rectangle(cr, std::round(f.left) + 0.5, std::round(f.top) + 0.5,
                  std::round(f.right - f.left), std::round(f.bottom - f.top));
  cairo_stroke(cr);

  SetFont(cr, kLabelFont);
  if (!options.x_label.empty()) {
    DrawText(cr, options.x_label, (f.left + f.right) / 2, f.bottom + 30, 0.5, 0.0);
  }
  if (!options.y_label.empty()) {
    DrawText(cr, options.y_label, 16, (f.top + f.bottom) / 2, 0.5, 0.0, -M_PI / 2);
  }
  if (!options.title.empty()) {
    SetFont(cr, kTitleFont, /*bold=*/true);
    DrawText(cr, options.title, width / 2.0, 12, 0.5, 0.0);
  }
}

void ApplyStyle(cairo_t* cr, const Series& series, Color color) {
  SetColor(cr, color);
  cairo_set_line_width(cr, series.line_width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  const double dashes[] = {7.0, 4.0};
  cairo_set_dash(cr, dashes, series.dashed ? 2 : 0, 0);
}

bool CheckDimensions(int width, int height, std::string* why) {
  if (width < 200 || height < 150 || width > 10000 || height > 10000) {
    *why = "chart size must be between 200x150 and 10000x10000";
    return false;
  }
  return true;
}

// Viridis (van der Walt & Smith, matplotlib), sampled at 11 points and interpolated.
Color Viridis(double t) {
  static constexpr std::array<std::array<double, 3>, 11> kStops = {{
      {0.267, 0.005, 0.329},
      {0.283, 0.141, 0.458},
      {0.254, 0.265, 0.530},
      {0.207, 0.372, 0.553},
      {0.164, 0.471, 0.558},
      {0.128, 0.567, 0.551},
      {0.135, 0.659, 0.518},
      {0.267, 0.749, 0.441},
      {0.478, 0.821, 0.318},
      {0.741, 0.873, 0.150},
      {0.993, 0.906, 0.144},
  }};
  t = std::clamp(t, 0.0, 1.0) * (kStops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - i;
  return {kStops[i][0] + f * (kStops[i + 1][0] - kStops[i][0]),
          kStops[i][1] + f * (kStops[i + 1][1] - kStops[i][1]),
          kStops[i][2] + f * (kStops[i + 1][2] - kStops[i][2])};
}

// Iso-lines of the grid at `levels` (marching squares, linear interpolation along cell edges),
// thin and translucent so that the colours stay readable.
void DrawContours(cairo_t* cr, const Frame& f, const HeatmapGrid& grid,
                  const std::vector<double>& levels) {
  const std::size_t nx = grid.x.size(), ny = grid.y.size();
  auto z = [&](std::size_t i, std::size_t j) { return grid.z[j * nx + i]; };
  cairo_save(cr);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.55);
  cairo_set_line_width(cr, 1.0);
  for (double level : levels) {
    for (std::size_t j = 0; j + 1 < ny; ++j) {
      for (std::size_t i = 0; i + 1 < nx; ++i) {
        // Corners counter-clockwise from (i, j); an edge is crossed where its ends straddle level.
        const double xs[4] = {grid.x[i], grid.x[i + 1], grid.x[i + 1], grid.x[i]};
        const double ys[4] = {grid.y[j], grid.y[j], grid.y[j + 1], grid.y[j + 1]};
        const double zs[4] = {z(i, j), z(i + 1, j), z(i + 1, j + 1), z(i, j + 1)};
        if (std::isnan(zs[0]) || std::isnan(zs[1]) || std::isnan(zs[2]) || std::isnan(zs[3])) {
          continue;
        }
        double px[4], py[4];
        int crossings = 0;
        for (int e = 0; e < 4; ++e) {
          const int a = e, b = (e + 1) % 4;
          if ((zs[a] < level) == (zs[b] < level)) continue;
          const double t = (level - zs[a]) / (zs[b] - zs[a]);
          px[crossings] = f.X(xs[a] + t * (xs[b] - xs[a]));
          py[crossings] = f.Y(ys[a] + t * (ys[b] - ys[a]));
          ++crossings;
        }
        for (int k = 0; k + 1 < crossings; k += 2) {
          cairo_move_to(cr, px[k], py[k]);
          cairo_line_to(cr, px[k + 1], py[k + 1]);
        }
      }
    }
  }
  cairo_stroke(cr);
  cairo_restore(cr);
}

// Piecewise-linear shapes whose corners are among their parameters (a discrete term's corners
// are every other parameter: drawn apart).
bool CornersAreParameters(fis::TermType type) {
  return type != fis::TermType::kDiscrete && fis::TermTypeOf(type).piecewise_linear;
}

}  // namespace

Color PaletteColor(std::size_t index) {
  static constexpr std::array<Color, 10> kTableau10 = {{
      {0.122, 0.467, 0.706},
      {1.000, 0.498, 0.055},
      {0.173, 0.627, 0.173},
      {0.839, 0.153, 0.157},
      {0.580, 0.404, 0.741},
      {0.549, 0.337, 0.294},
      {0.890, 0.467, 0.761},
      {0.498, 0.498, 0.498},
      {0.737, 0.741, 0.133},
      {0.090, 0.745, 0.812},
  }};
  return kTableau10[index % kTableau10.size()];
}

bool ChartOptions::IsValid(std::string* why) const {
  if (!CheckDimensions(width, height, why)) return false;
  if (!std::isnan(x_min) && !std::isnan(x_max) && !(x_min < x_max)) {
    *why = "x_min must be less than x_max";
    return false;
  }
  if (!std::isnan(y_min) && !std::isnan(y_max) && !(y_min < y_max)) {
    *why = "y_min must be less than y_max";
    return false;
  }
  if (log_y && !std::isnan(y_min) && !(y_min > 0)) {
    *why = "a logarithmic y axis needs y_min > 0";
    return false;
  }
  return true;
}

bool HeatmapGrid::IsValid(std::string* why) const {
  if (x.size() < 2 || y.size() < 2) {
    *why = "a heat map needs at least 2 x 2 grid points";
    return false;
  }
  if (z.size() != x.size() * y.size()) {
    *why = fmt::format("z has {} values, the grid needs {}", z.size(), x.size() * y.size());
    return false;
  }
  for (const std::vector<double>* axis : {&x, &y}) {
    const double step = ((*axis).back() - (*axis).front()) / ((*axis).size() - 1);
    if (!(step > 0) || !std::isfinite(step)) {
      *why = "grid coordinates must be finite and increasing";
      return false;
    }
    for (std::size_t i = 0; i < axis->size(); ++i) {
      if (std::abs((*axis)[i] - ((*axis).front() + i * step)) > step * 1e-6) {
        *why = "grid coordinates must be evenly spaced";
        return false;
      }
    }
  }
  if (!std::isnan(z_min) && !std::isnan(z_max) && !(z_min < z_max)) {
    *why = "z_min must be less than z_max";
    return false;
  }
  return true;
}

bool PlotLines(const std::vector<Series>& series, const ChartOptions& options,
               const std::string& path, std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    *error = path + ": error: " + why;
    return false;
  }
  Range xs, ys;
  for (const Series& s : series) {
    if (s.x.size() != s.y.size()) {
      *error = path + ": error: series '" + s.label + "' has " + std::to_string(s.x.size()) +
               " x values and " + std::to_string(s.y.size()) + " y values";
      return false;
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i]) || (options.log_y && !(s.y[i] > 0))) continue;
      xs.Add(s.x[i]);
      ys.Add(s.y[i]);
    }
  }

  auto draw = [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    Frame f;
    f.log_y = options.log_y;
    ResolveRange(options.x_min, options.x_max, xs, false, &f.x_min, &f.x_max);
    ResolveRange(options.y_min, options.y_max, ys, options.log_y, &f.y_min, &f.y_max);

    SetFont(cr, kLabelFont);
    double legend_width = 0;
    bool any_label = false;
    for (const Series& s : series) {
      if (s.label.empty()) continue;
      any_label = true;
      legend_width = std::max(legend_width, TextWidth(cr, s.label));
    }
    const bool legend = options.legend && any_label;
    legend_width += 48;  // line sample and padding

    const std::vector<double> y_ticks =
        f.log_y ? LogTicks(f.y_min, f.y_max) : Ticks(f.y_min, f.y_max, 6);
    f.left = 34 + TickLabelWidth(cr, y_ticks, NiceStep(f.y_max - f.y_min, 6)) + 12;
    f.top = options.title.empty() ? 18 : 42;
    f.right = options.width - (legend ? legend_width + 24 : 24);
    f.bottom = options.height - (options.x_label.empty() ? 34 : 56);

    DrawAxes(cr, f, options, options.width);

    cairo_save(cr);
    cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
    cairo_clip(cr);
    for (std::size_t k = 0; k < series.size(); ++k) {
      const Series& s = series[k];
      const Color color = s.color.value_or(PaletteColor(k));
      ApplyStyle(cr, s, color);
      bool pen_down = false;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const bool usable =
            std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!options.log_y || s.y[i] > 0);
        if (!usable) {
          pen_down = false;
          continue;
        }
        if (pen_down) {
          cairo_line_to(cr, f.X(s.x[i]), f.Y(s.y[i]));
        } else {
          cairo_move_to(cr, f.X(s.x[i]), f.Y(s.y[i]));
          pen_down = true;
        }
      }
      cairo_stroke(cr);
      if (s.markers) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
          if (options.log_y && !(s.y[i] > 0)) continue;
          cairo_arc(cr, f.X(s.x[i]), f.Y(s.y[i]), s.line_width + 1.5, 0, 2 * M_PI);
          cairo_fill(cr);
        }
      }
    }
    cairo_restore(cr);

    if (legend) {
      double x = f.right + 18, y = f.top + 4;
      SetFont(cr, kLabelFont);
      for (std::size_t k = 0; k < series.size(); ++k) {
        const Series& s = series[k];
        if (s.label.empty()) continue;
        ApplyStyle(cr, s, s.color.value_or(PaletteColor(k)));
        cairo_move_to(cr, x, y + 9);
        cairo_line_to(cr, x + 28, y + 9);
        cairo_stroke(cr);
        SetColor(cr, kInk);
        DrawText(cr, s.label, x + 36, y + 9, 0.0, 0.5);
        y += 22;
      }
    }
  };
  return Render(path, options.width, options.height, draw, error);
}

bool PlotHeatmap(const HeatmapGrid& grid, const ChartOptions& options, const std::string& path,
                 std::string* error) {
  std::string why;
  if (!options.IsValid(&why) || !grid.IsValid(&why)) {
    *error = path + ": error: " + why;
    return false;
  }
  Range zs;
  for (double z : grid.z) zs.Add(z);
  double z_min = std::isnan(grid.z_min) ? (zs.valid() ? zs.min : 0.0) : grid.z_min;
  double z_max = std::isnan(grid.z_max) ? (zs.valid() ? zs.max : 1.0) : grid.z_max;
  if (!(z_max > z_min)) z_max = z_min + 1.0;

  const int nx = static_cast<int>(grid.x.size()), ny = static_cast<int>(grid.y.size());
  auto draw = [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    Frame f;
    f.x_min = grid.x.front();
    f.x_max = grid.x.back();
    f.y_min = grid.y.front();
    f.y_max = grid.y.back();
    const std::vector<double> y_ticks = Ticks(f.y_min, f.y_max, 6);
    const std::vector<double> z_ticks = Ticks(z_min, z_max, 6);
    const double z_step = NiceStep(z_max - z_min, 6);
    const double bar_labels = TickLabelWidth(cr, z_ticks, z_step);
    f.left = 34 + TickLabelWidth(cr, y_ticks, NiceStep(f.y_max - f.y_min, 6)) + 12;
    f.top = options.title.empty() ? 18 : 42;
    f.right = options.width - (24 + 18 + 8 + bar_labels + (grid.z_label.empty() ? 12 : 34));
    f.bottom = options.height - (options.x_label.empty() ? 34 : 56);
    // A square plot area looks right for a control surface over two inputs; centre it with
    // its colour bar in the width there is.
    const double side = std::min(f.right - f.left, f.bottom - f.top);
    const double shift = (f.right - f.left - side) / 2;
    f.left += shift;
    f.right = f.left + side;
    f.bottom = f.top + side;

    // The grid as an image, one pixel per grid point, scaled so pixel centres sit on the grid
    // points and blended bilinearly between them.
    cairo_surface_t* image = cairo_image_surface_create(CAIRO_FORMAT_RGB24, nx, ny);
    cairo_surface_flush(image);
    unsigned char* pixels = cairo_image_surface_get_data(image);
    const int stride = cairo_image_surface_get_stride(image);
    for (int j = 0; j < ny; ++j) {
      auto* row = reinterpret_cast<std::uint32_t*>(pixels + (ny - 1 - j) * stride);
      for (int i = 0; i < nx; ++i) {
        const double z = grid.z[static_cast<std::size_t>(j) * nx + i];
        const Color c =
            std::isnan(z) ? Color{0.6, 0.6, 0.6} : Viridis((z - z_min) / (z_max - z_min));
        row[i] = (static_cast<std::uint32_t>(std::lround(c.r * 255)) << 16) |
                 (static_cast<std::uint32_t>(std::lround(c.g * 255)) << 8) |
                 static_cast<std::uint32_t>(std::lround(c.b * 255));
      }
    }
    cairo_surface_mark_dirty(image);
    cairo_pattern_t* pattern = cairo_pattern_create_for_surface(image);
    cairo_matrix_t matrix;
    const double sx = (nx - 1) / (f.right - f.left), sy = (ny - 1) / (f.bottom - f.top);
    cairo_matrix_init(&matrix, sx, 0, 0, sy, 0.5 - f.left * sx, 0.5 - f.top * sy);
    cairo_pattern_set_matrix(pattern, &matrix);
    cairo_pattern_set_filter(pattern, CAIRO_FILTER_BILINEAR);
    cairo_pattern_set_extend(pattern, CAIRO_EXTEND_PAD);
    cairo_set_source(cr, pattern);
    cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
    cairo_fill(cr);
    cairo_pattern_destroy(pattern);
    cairo_surface_destroy(image);
    DrawContours(cr, f, grid, Ticks(z_min, z_max, 6));

    // Axes without grid lines over the colours: draw only ticks, labels and the frame.
    ChartOptions axes = options;
    const std::vector<double> x_ticks = Ticks(f.x_min, f.x_max, 7);
    const double x_step = NiceStep(f.x_max - f.x_min, 7);
    const double y_step = NiceStep(f.y_max - f.y_min, 6);
    SetColor(cr, kInk);
    cairo_set_line_width(cr, 1.0);
    SetFont(cr, kTickFont);
    for (double t : x_ticks) {
      const double x = std::round(f.X(t)) + 0.5;
      cairo_move_to(cr, x, f.bottom);
      cairo_line_to(cr, x, f.bottom + 5);
      cairo_stroke(cr);
      DrawText(cr, TickLabel(t, x_step), x, f.bottom + 8, 0.5, 0.0);
    }
    for (double t : y_ticks) {
      const double y = std::round(f.Y(t)) + 0.5;
      cairo_move_to(cr, f.left - 5, y);
      cairo_line_to(cr, f.left, y);
      cairo_stroke(cr);
      DrawText(cr, TickLabel(t, y_step), f.left - 8, y, 1.0, 0.5);
    }
    cairo_rectangle(cr, std::round(f.left) + 0.5, std::round(f.top) + 0.5,
                    std::round(f.right - f.left), std::round(f.bottom - f.top));
    cairo_stroke(cr);
    SetFont(cr, kLabelFont);
    if (!axes.x_label.empty()) {
      DrawText(cr, axes.x_label, (f.left + f.right) / 2, f.bottom + 30, 0.5, 0.0);
    }
    if (!axes.y_label.empty()) {
      DrawText(cr, axes.y_label, 16 + shift, (f.top + f.bottom) / 2, 0.5, 0.0, -M_PI / 2);
    }
    if (!axes.title.empty()) {
      SetFont(cr, kTitleFont, /*bold=*/true);
      DrawText(cr, axes.title, (f.left + f.right) / 2, 12, 0.5, 0.0);
    }

    // Colour bar.
    const double bar_left = f.right + 24, bar_right = bar_left + 18;
    cairo_pattern_t* gradient = cairo_pattern_create_linear(0, f.bottom, 0, f.top);
    for (int k = 0; k <= 20; ++k) {
      const Color c = Viridis(k / 20.0);
      cairo_pattern_add_color_stop_rgb(gradient, k / 20.0, c.r, c.g, c.b);
    }
    cairo_set_source(cr, gradient);
    cairo_rectangle(cr, bar_left, f.top, bar_right - bar_left, f.bottom - f.top);
    cairo_fill(cr);
    cairo_pattern_destroy(gradient);
    SetColor(cr, kInk);
    cairo_rectangle(cr, std::round(bar_left) + 0.5, std::round(f.top) + 0.5,
                    std::round(bar_right - bar_left), std::round(f.bottom - f.top));
    cairo_stroke(cr);
    SetFont(cr, kTickFont);
    for (double t : z_ticks) {
      const double y =
          std::round(f.bottom - (t - z_min) / (z_max - z_min) * (f.bottom - f.top)) + 0.5;
      cairo_move_to(cr, bar_right, y);
      cairo_line_to(cr, bar_right + 4, y);
      cairo_stroke(cr);
      DrawText(cr, TickLabel(t, z_step), bar_right + 7, y, 0.0, 0.5);
    }
    if (!grid.z_label.empty()) {
      SetFont(cr, kLabelFont);
      DrawText(cr, grid.z_label, bar_right + 7 + bar_labels + 22, (f.top + f.bottom) / 2, 0.5, 0.0,
               M_PI / 2);
    }
  };
  return Render(path, options.width, options.height, draw, error);
}

std::vector<Series> MembershipSeries(const fis::Variable& variable, int samples) {
  std::vector<Series> result;
  const double min = variable.min, max = variable.max;
  if (!(max > min) || samples < 2) return result;
  for (const fis::Term& term : variable.terms) {
    Series series;
    series.label = term.name;
    if (term.type == fis::TermType::kConstant && !term.params.empty()) {
      // A TSK constant is a singleton: a spike of its height at its value.
      const double v = term.params[0];
      series.x = {v, v};
      series.y = {0.0, term.height};
      result.push_back(std::move(series));
      continue;
    }
    std::vector<double> xs;
    for (int i = 0; i < samples; ++i) {
      xs.push_back(i == samples - 1 ? max : min + (max - min) * i / (samples - 1));
    }
    if (CornersAreParameters(term.type)) {
      // Corners exactly, and both sides of vertical edges.
      const double eps = (max - min) * 1e-9;
      for (double p : term.params) {
        if (!std::isfinite(p)) continue;
        for (double q : {p - eps, p, p + eps}) {
          if (q >= min && q <= max) xs.push_back(q);
        }
      }
    } else if (term.type == fis::TermType::kDiscrete) {
      for (std::size_t i = 0; i + 1 < term.params.size(); i += 2) {
        if (term.params[i] >= min && term.params[i] <= max) xs.push_back(term.params[i]);
      }
    }
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    bool any = false;
    for (double x : xs) {
      const double y = fis::Membership(term, x);
      series.x.push_back(x);
      series.y.push_back(y);
      any = any || std::isfinite(y);
    }
    // Lift the pen where the term is zero away from its support, so that the terms' zero
    // stretches do not pile up on the x axis.
    std::vector<double> lifted = series.y;
    for (std::size_t i = 0; i < lifted.size(); ++i) {
      const bool zero = series.y[i] == 0.0;
      const bool next_to_support =
          (i > 0 && series.y[i - 1] != 0.0) || (i + 1 < lifted.size() && series.y[i + 1] != 0.0);
      if (zero && !next_to_support) lifted[i] = kNaN;
    }
    series.y = std::move(lifted);
    if (any) result.push_back(std::move(series));  // linear/function terms have no curve
  }
  return result;
}

namespace {

ChartOptions MembershipDefaults(const fis::Variable& variable, const ChartOptions& options) {
  ChartOptions o = options;
  if (o.title.empty()) o.title = variable.name;
  if (o.x_label.empty()) o.x_label = variable.name;
  if (o.y_label.empty()) o.y_label = "membership";
  if (std::isnan(o.x_min)) o.x_min = variable.min;
  if (std::isnan(o.x_max)) o.x_max = variable.max;
  if (std::isnan(o.y_min)) o.y_min = 0.0;
  if (std::isnan(o.y_max)) o.y_max = 1.05;
  return o;
}

}  // namespace

bool PlotMembership(const fis::Variable& variable, const ChartOptions& options,
                    const std::string& path, std::string* error) {
  if (!(variable.max > variable.min)) {
    *error = path + ": error: variable '" + variable.name + "' has an empty range";
    return false;
  }
  return PlotLines(MembershipSeries(variable), MembershipDefaults(variable, options), path, error);
}

bool PlotMembershipComparison(const fis::Variable& before, const fis::Variable& after,
                              const ChartOptions& options, const std::string& path,
                              std::string* error) {
  fis::Variable span = after;
  span.min = std::min(before.min, after.min);
  span.max = std::max(before.max, after.max);
  if (!(span.max > span.min)) {
    *error = path + ": error: variable '" + after.name + "' has an empty range";
    return false;
  }
  fis::Variable before_span = before, after_span = after;
  before_span.min = after_span.min = span.min;
  before_span.max = after_span.max = span.max;

  // One colour per term name, in the order the terms first appear (after, then before).
  std::map<std::string, std::size_t> colour_of;
  for (const fis::Term& t : after.terms) colour_of.emplace(t.name, colour_of.size());
  for (const fis::Term& t : before.terms) colour_of.emplace(t.name, colour_of.size());

  std::vector<Series> series;
  for (Series s : MembershipSeries(after_span)) {
    s.color = PaletteColor(colour_of[s.label]);
    series.push_back(std::move(s));
  }
  for (Series s : MembershipSeries(before_span)) {
    s.color = PaletteColor(colour_of[s.label]);
    s.dashed = true;
    s.line_width = 1.5;
    s.label.clear();  // the legend names each term once, by its solid (after) line
    series.push_back(std::move(s));
  }
  // Legend entries for the two line styles.
  Series solid, dashed;
  solid.label = "after";
  solid.color = Color{0.3, 0.3, 0.3};
  dashed.label = "before";
  dashed.color = solid.color;
  dashed.dashed = true;
  dashed.line_width = 1.5;
  series.push_back(std::move(solid));
  series.push_back(std::move(dashed));
  return PlotLines(series, MembershipDefaults(span, options), path, error);
}

}  // namespace terrafis::plot
