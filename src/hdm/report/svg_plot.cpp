#include "hdm/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string_view>

#include "hdm/core/error.h"
#include "hdm/report/escape.h"
#include "hdm/report/ticks.h"

namespace hdm::report {
namespace {

constexpr double kMaxMagnitude = 1e300;  // larger values are treated as missing (their spans overflow)
constexpr std::string_view kFontFamily =
    "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, 'Liberation Sans', 'DejaVu Sans', sans-serif";
constexpr std::string_view kAxisColour = "#444";
constexpr std::string_view kGridColour = "#e6e6e6";
constexpr std::string_view kTextColour = "#222";
constexpr std::string_view kMutedColour = "#888";

bool usable(double v) {
  return std::isfinite(v) && std::abs(v) <= kMaxMagnitude;
}

// A pixel coordinate with one decimal, "12" rather than "12.0".
std::string px(double v) {
  if (!std::isfinite(v)) v = 0;
  std::string s = fmt::format("{:.1f}", v);
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  if (s == "-0") s = "0";
  return s;
}

// Width of a label in pixels, estimated from its code points (no font metrics without a browser).
double text_width(std::string_view s, double font_px) {
  std::size_t code_points = 0;
  for (char c : s)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++code_points;
  return 0.56 * font_px * static_cast<double>(code_points);
}

// Tick labels use the typographic minus sign.
std::string tick_text(const std::string& label) {
  std::string out;
  for (char c : label) {
    if (c == '-') {
      out += "\xE2\x88\x92";
    } else {
      out += c;
    }
  }
  return out;
}

struct Fonts {
  double title, label, tick;
};

Fonts fonts_for(int width, int height) {
  const double base = std::clamp(std::min(width / 52.0, height / 24.0), 9.0, 12.0);
  return {base + 1.5, base, std::max(base - 1.0, 8.5)};
}

// Linear map from data to pixels; halves keep spans near the largest double finite.
struct Scale {
  double lo, hi, px_lo, px_hi;
  double operator()(double v) const { return px_lo + (0.5 * v - 0.5 * lo) / (0.5 * hi - 0.5 * lo) * (px_hi - px_lo); }
};

struct LegendEntry {
  std::string name, colour, style;
};

// Legend rows laid out left to right within max_width; returns the row count.
struct Legend {
  std::vector<LegendEntry> entries;
  std::vector<std::pair<double, int>> positions;  // x offset and row of each entry
  int rows = 0;
};

constexpr double kSwatch = 18;

Legend layout_legend(std::vector<LegendEntry> entries, double max_width, double font) {
  Legend legend;
  legend.entries = std::move(entries);
  double x = 0;
  int row = 0;
  for (const auto& e : legend.entries) {
    const double w = kSwatch + 5 + text_width(e.name, font) + 14;
    if (x > 0 && x + w > max_width) {
      x = 0;
      ++row;
    }
    legend.positions.emplace_back(x, row);
    x += w;
  }
  legend.rows = legend.entries.empty() ? 0 : row + 1;
  return legend;
}

std::string dash_attribute(const std::string& style) {
  return style == "dashed" ? R"( stroke-dasharray="6 4")" : "";
}

void draw_legend(std::string& out, const Legend& legend, double left, double top, double font) {
  const double row_height = font * 1.45;
  for (std::size_t i = 0; i < legend.entries.size(); ++i) {
    const auto& e = legend.entries[i];
    const double x = left + legend.positions[i].first;
    const double y = top + row_height * legend.positions[i].second + row_height * 0.5;
    if (e.style == "points") {
      out += fmt::format(R"(<circle cx="{}" cy="{}" r="3" fill="{}"/>)", px(x + kSwatch / 2), px(y), e.colour);
    } else {
      out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="2"{}/>)", px(x), px(y), px(x + kSwatch), px(y),
                         e.colour, dash_attribute(e.style));
    }
    out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" dominant-baseline="central" fill="{}">{}</text>)", px(x + kSwatch + 5), px(y),
                       px(font), kTextColour, escape(e.name));
  }
}

struct Point {
  double x, y;
};

// Keeps at most first, minimum, maximum and last of each run of points in the same pixel column.
std::vector<Point> decimate(const std::vector<Point>& points) {
  if (points.size() <= 4) return points;
  std::vector<Point> out;
  std::size_t begin = 0;
  while (begin < points.size()) {
    const double column = std::floor(points[begin].x);
    std::size_t end = begin + 1;
    while (end < points.size() && std::floor(points[end].x) == column) ++end;
    if (end - begin <= 4) {
      out.insert(out.end(), points.begin() + static_cast<std::ptrdiff_t>(begin), points.begin() + static_cast<std::ptrdiff_t>(end));
    } else {
      std::size_t lo = begin, hi = begin;
      for (std::size_t i = begin; i < end; ++i) {
        if (points[i].y < points[lo].y) lo = i;
        if (points[i].y > points[hi].y) hi = i;
      }
      std::vector<std::size_t> keep = {begin, lo, hi, end - 1};
      std::sort(keep.begin(), keep.end());
      keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
      for (std::size_t i : keep) out.push_back(points[i]);
    }
    begin = end;
  }
  return out;
}

// The band of a series (band_low..band_high), one closed polygon per run of usable points.
void draw_band(std::string& out, const Series& s, const std::string& colour, const Scale& sx, const Scale& sy) {
  if (s.band_low.empty()) return;
  std::string d;
  std::size_t i = 0;
  const std::size_t n = s.x.size();
  while (i < n) {
    while (i < n && !(usable(s.x[i]) && usable(s.band_low[i]) && usable(s.band_high[i]))) ++i;
    const std::size_t begin = i;
    while (i < n && usable(s.x[i]) && usable(s.band_low[i]) && usable(s.band_high[i])) ++i;
    if (i - begin < 2) continue;
    d += fmt::format("M{},{}", px(sx(s.x[begin])), px(sy(s.band_high[begin])));
    for (std::size_t k = begin + 1; k < i; ++k) d += fmt::format("L{},{}", px(sx(s.x[k])), px(sy(s.band_high[k])));
    for (std::size_t k = i; k-- > begin;) d += fmt::format("L{},{}", px(sx(s.x[k])), px(sy(s.band_low[k])));
    d += "Z";
  }
  if (!d.empty()) out += fmt::format(R"(<path d="{}" fill="{}" fill-opacity="0.18" stroke="none"/>)", d, colour);
}

const std::string& series_colour(const Series& s, std::size_t i) {
  return s.colour.empty() ? palette()[i % palette().size()] : s.colour;
}

void draw_series(std::string& out, const Series& s, const std::string& colour, const Scale& sx, const Scale& sy) {
  // Split into segments at unusable values, in pixel coordinates.
  std::vector<std::vector<Point>> segments(1);
  const std::size_t n = s.x.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (usable(s.x[i]) && usable(s.y[i])) {
      segments.back().push_back({sx(s.x[i]), sy(s.y[i])});
    } else if (!segments.back().empty()) {
      segments.emplace_back();
    }
  }
  std::string lines, dots;
  for (const auto& segment : segments) {
    if (segment.empty()) continue;
    const std::vector<Point> points = decimate(segment);
    if (s.style == "points" || points.size() == 1) {
      for (const auto& p : points) dots += fmt::format("M{},{}h0", px(p.x), px(p.y));
      continue;
    }
    lines += fmt::format("M{},{}L", px(points[0].x), px(points[0].y));
    for (std::size_t i = 1; i < points.size(); ++i) lines += fmt::format("{}{},{}", i == 1 ? "" : " ", px(points[i].x), px(points[i].y));
  }
  const std::string title = s.name.empty() ? "" : fmt::format("<title>{}</title>", escape(s.name));
  if (!lines.empty())
    out +=
        fmt::format(R"(<path d="{}" fill="none" stroke="{}" stroke-width="1.6" stroke-linejoin="round" stroke-linecap="round"{}>{}</path>)",
                    lines, colour, dash_attribute(s.style), title);
  // Zero-length subpaths with round caps render as dots: compact for thousands of points.
  if (!dots.empty())
    out += fmt::format(R"(<path d="{}" fill="none" stroke="{}" stroke-width="3.5" stroke-linecap="round">{}</path>)", dots, colour, title);
}

struct Area {
  double left, top, right, bottom;
  double width() const { return right - left; }
  double height() const { return bottom - top; }
};

// Grid lines, axis lines, ticks with numbers and the y axis label; x tick labels only when x_ticks
// is given (bar charts label categories instead).
void draw_axes(std::string& out, const Area& a, const Ticks& yt, const Scale& sy, const Ticks* xt, const Scale* sx, const Fonts& f) {
  const std::vector<std::string> ylabels = format_ticks(yt.values, yt.step);
  for (std::size_t i = 0; i < yt.values.size(); ++i) {
    const double y = sy(yt.values[i]);
    if (yt.values[i] != 0.0 || !(yt.lo < 0.0 && yt.hi > 0.0))
      out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}"/>)", px(a.left), px(y), px(a.right), px(y), kGridColour);
    out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}"/>)", px(a.left - 4), px(y), px(a.left), px(y), kAxisColour);
    out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" text-anchor="end" dominant-baseline="central" fill="{}">{}</text>)",
                       px(a.left - 7), px(y), px(f.tick), kTextColour, tick_text(ylabels[i]));
  }
  if (xt && sx) {
    const std::vector<std::string> xlabels = format_ticks(xt->values, xt->step);
    for (std::size_t i = 0; i < xt->values.size(); ++i) {
      const double x = (*sx)(xt->values[i]);
      out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}"/>)", px(x), px(a.top), px(x), px(a.bottom), kGridColour);
      out +=
          fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}"/>)", px(x), px(a.bottom), px(x), px(a.bottom + 4), kAxisColour);
      out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" text-anchor="middle" fill="{}">{}</text>)", px(x), px(a.bottom + 6 + f.tick),
                         px(f.tick), kTextColour, tick_text(xlabels[i]));
    }
  }
  // Zero line when zero is inside the value range.
  if (yt.lo < 0.0 && yt.hi > 0.0) {
    const double y0 = sy(0.0);
    out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#9a9a9a"/>)", px(a.left), px(y0), px(a.right), px(y0));
  }
  out += fmt::format(R"(<path d="M{},{}V{}H{}" fill="none" stroke="{}"/>)", px(a.left), px(a.top), px(a.bottom), px(a.right), kAxisColour);
}

double max_label_width(const Ticks& t, double font) {
  double w = 0;
  for (const auto& label : format_ticks(t.values, t.step)) w = std::max(w, text_width(label, font));
  return w;
}

// About one tick per 38 px of height, at least four.
Ticks value_ticks(double lo, double hi, double height_px) {
  return nice_ticks(lo, hi, std::max(4, static_cast<int>(height_px / 38)), true);
}

// About one tick per 70 px of width, fewer when the labels would touch.
Ticks x_ticks(double lo, double hi, double width_px, double font) {
  for (int target = std::max(3, static_cast<int>(width_px / 70));; --target) {
    Ticks t = nice_ticks(lo, hi, target, false);
    const double spacing = width_px * t.step / (0.5 * t.hi - 0.5 * t.lo) / 2.0;
    if (target <= 2 || max_label_width(t, font) + 10 < spacing) return t;
  }
}

void draw_title(std::string& out, const std::string& title, double x, double y, const Fonts& f) {
  if (title.empty()) return;
  out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" font-weight="600" text-anchor="middle" fill="{}">{}</text>)", px(x), px(y),
                     px(f.title), kTextColour, escape(title));
}

void draw_y_label(std::string& out, const std::string& label, double x, double y, const Fonts& f) {
  if (label.empty()) return;
  out += fmt::format(R"svg(<text transform="translate({},{}) rotate(-90)" font-size="{}" text-anchor="middle" fill="{}">{}</text>)svg",
                     px(x), px(y), px(f.label), kTextColour, escape(label));
}

void draw_no_data(std::string& out, const Area& a, const Fonts& f) {
  out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" text-anchor="middle" dominant-baseline="central" fill="{}">no data</text>)",
                     px(0.5 * (a.left + a.right)), px(0.5 * (a.top + a.bottom)), px(f.label), kMutedColour);
}

std::string open_svg(int width, int height, const std::string& title) {
  return fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" class="hdm-plot" width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img" )"
      R"(aria-label="{2}" font-family="{3}"><title>{2}</title>)",
      width, height, escape(title.empty() ? "plot" : title), kFontFamily);
}

std::string line_plot_body(const LinePlot& plot, int width, int height) {
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (const auto& s : plot.series) {
    if (s.x.size() != s.y.size())
      fail("report: series '{}' of plot '{}' has {} x values and {} y values; give one x per y", s.name, plot.title, s.x.size(),
           s.y.size());
    if (!s.band_low.empty() || !s.band_high.empty()) {
      if (s.band_low.size() != s.x.size() || s.band_high.size() != s.x.size())
        fail("report: the band of series '{}' of plot '{}' has {} low and {} high values for {} points; give one of each per point", s.name,
             plot.title, s.band_low.size(), s.band_high.size(), s.x.size());
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!usable(s.x[i]) || !usable(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]);
      yhi = std::max(yhi, s.y[i]);
      if (!s.band_low.empty() && usable(s.band_low[i]) && usable(s.band_high[i])) {
        ylo = std::min(ylo, s.band_low[i]);
        yhi = std::max(yhi, s.band_high[i]);
      }
    }
  }
  const bool has_data = xlo <= xhi;
  if (has_data && usable(plot.x_min) && usable(plot.x_max) && plot.x_min < plot.x_max) xlo = plot.x_min, xhi = plot.x_max;
  const Fonts f = fonts_for(width, height);

  std::vector<LegendEntry> entries;
  if (plot.series.size() > 1) {
    for (std::size_t i = 0; i < plot.series.size(); ++i) {
      const auto& s = plot.series[i];
      entries.push_back({s.name.empty() ? fmt::format("series {}", i + 1) : s.name, series_colour(s, i), s.style});
    }
  }
  const double pad = 6;
  const double title_height = plot.title.empty() ? 0 : f.title * 1.5;
  const Legend legend = layout_legend(entries, width - 2 * pad, f.tick);
  const double legend_top = pad + title_height;
  const double top = legend_top + legend.rows * f.tick * 1.45 + f.tick * 0.8;
  const double bottom = height - pad - (plot.x_label.empty() ? 0 : f.label * 1.5) - f.tick * 1.6 - 4;

  const Ticks yt = value_ticks(ylo, yhi, bottom - top);
  const double left = pad + (plot.y_label.empty() ? 0 : f.label * 1.6) + max_label_width(yt, f.tick) + 9;
  const double right = width - pad - 10;
  Area a{left, top, right, bottom};
  const Ticks xt = x_ticks(xlo, xhi, a.width(), f.tick);
  const Scale sx{xt.lo, xt.hi, a.left, a.right};
  const Scale sy{yt.lo, yt.hi, a.bottom, a.top};

  std::string out;
  for (const auto& [from, to] : plot.shaded_x) {
    if (!usable(from) || !usable(to)) continue;
    const double x0 = std::clamp(sx(std::min(from, to)), a.left, a.right);
    const double x1 = std::clamp(sx(std::max(from, to)), a.left, a.right);
    if (x1 > x0)
      out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="#d9d9d9" fill-opacity="0.45"/>)", px(x0), px(a.top),
                         px(x1 - x0), px(a.height()));
  }
  draw_axes(out, a, yt, sy, &xt, &sx, f);
  if (has_data) {
    for (std::size_t i = 0; i < plot.series.size(); ++i) draw_band(out, plot.series[i], series_colour(plot.series[i], i), sx, sy);
    for (std::size_t mi = 0; mi < plot.markers.size(); ++mi) {
      const VerticalMarker& m = plot.markers[mi];
      if (!usable(m.x) || sx(m.x) < a.left || sx(m.x) > a.right) continue;
      const std::string colour = m.colour.empty() ? std::string(kMutedColour) : m.colour;
      out += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="{3}" stroke-dasharray="3 3"/>)", px(sx(m.x)), px(a.top),
                         px(a.bottom), colour);
      if (!m.label.empty())
        out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" text-anchor="start" fill="{}">{}</text>)", px(sx(m.x) + 2),
                           px(a.top + f.tick * (1.0 + 0.9 * static_cast<double>(mi))), px(f.tick * 0.85), colour, escape(m.label));
    }
    for (std::size_t i = 0; i < plot.series.size(); ++i) draw_series(out, plot.series[i], series_colour(plot.series[i], i), sx, sy);
  } else {
    draw_no_data(out, a, f);
  }
  draw_title(out, plot.title, 0.5 * width, pad + f.title, f);
  if (legend.rows > 0) {
    const double legend_left = pad + std::max(0.0, a.left - pad);
    const Legend fitted = layout_legend(legend.entries, width - legend_left - pad, f.tick);
    draw_legend(out, fitted, legend_left, legend_top, f.tick);
  }
  if (!plot.x_label.empty())
    out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" text-anchor="middle" fill="{}">{}</text>)", px(0.5 * (a.left + a.right)),
                       px(height - pad - f.label * 0.3), px(f.label), kTextColour, escape(plot.x_label));
  draw_y_label(out, plot.y_label, pad + f.label * 0.8, 0.5 * (a.top + a.bottom), f);
  return out;
}

}  // namespace

const std::vector<std::string>& palette() {
  // Okabe & Ito (2008), yellow last: it is faint on white.
  static const std::vector<std::string> colours = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"};
  return colours;
}

std::string svg_line_plot(const LinePlot& plot, int width_px, int height_px) {
  width_px = std::max(width_px, 120);
  height_px = std::max(height_px, 90);
  return open_svg(width_px, height_px, plot.title) + line_plot_body(plot, width_px, height_px) + "</svg>";
}

std::string svg_grid(const std::vector<LinePlot>& plots, int columns, int cell_width_px, int cell_height_px) {
  columns = std::max(columns, 1);
  cell_width_px = std::max(cell_width_px, 120);
  cell_height_px = std::max(cell_height_px, 90);
  const int used_columns = plots.empty() ? 1 : std::min<int>(columns, static_cast<int>(plots.size()));
  const int rows =
      std::max<int>(1, static_cast<int>((plots.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns)));
  const int width = used_columns * cell_width_px, height = rows * cell_height_px;
  std::string out = open_svg(width, height, plots.empty() ? "no plots" : fmt::format("{} plots", plots.size()));
  if (plots.empty()) {
    const Fonts f = fonts_for(width, height);
    draw_no_data(out, Area{0, 0, static_cast<double>(width), static_cast<double>(height)}, f);
  }
  for (std::size_t i = 0; i < plots.size(); ++i) {
    const int col = static_cast<int>(i % static_cast<std::size_t>(columns));
    const int row = static_cast<int>(i / static_cast<std::size_t>(columns));
    out += fmt::format(R"(<svg x="{}" y="{}" width="{}" height="{}">)", col * cell_width_px, row * cell_height_px, cell_width_px,
                       cell_height_px);
    out += line_plot_body(plots[i], cell_width_px, cell_height_px);
    out += "</svg>";
  }
  return out + "</svg>";
}

std::string svg_bar_chart(const BarChart& chart, int width_px, int height_px) {
  width_px = std::max(width_px, 160);
  height_px = std::max(height_px, 120);
  const std::size_t n_series = chart.values.size();
  const std::size_t n_categories = chart.categories.size();
  if (!chart.series_names.empty() && chart.series_names.size() != n_series)
    fail("report: bar chart '{}' has {} series names but {} rows of values; give one row per series", chart.title,
         chart.series_names.size(), n_series);
  double lo = 0, hi = 0;
  bool has_data = false;
  for (std::size_t s = 0; s < n_series; ++s) {
    if (chart.values[s].size() != n_categories)
      fail("report: bar chart '{}' series {} has {} values for {} categories; give one value per category", chart.title, s + 1,
           chart.values[s].size(), n_categories);
    for (double v : chart.values[s]) {
      if (!usable(v)) continue;
      has_data = true;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (lo == 0 && hi == 0) hi = 1;  // all zero or empty: an upward axis from zero

  const Fonts f = fonts_for(width_px, height_px);
  const double pad = 6;
  std::vector<LegendEntry> entries;
  if (n_series > 1) {
    for (std::size_t s = 0; s < n_series; ++s) {
      const std::string name = s < chart.series_names.size() ? chart.series_names[s] : "";
      entries.push_back({name.empty() ? fmt::format("series {}", s + 1) : name, palette()[s % palette().size()], "bar"});
    }
  }
  const double title_height = chart.title.empty() ? 0 : f.title * 1.5;
  const Legend legend = layout_legend(entries, width_px - 2 * pad, f.tick);
  const double legend_top = pad + title_height;
  const double top = legend_top + legend.rows * f.tick * 1.45 + f.tick * 0.8;

  // Category labels: horizontal when they fit their slot, otherwise rotated.
  const double slot_estimate = (width_px - 80.0) / static_cast<double>(std::max<std::size_t>(n_categories, 1));
  double widest = 0;
  for (const auto& c : chart.categories) widest = std::max(widest, text_width(c, f.tick));
  const bool rotate = widest > slot_estimate * 0.92;
  constexpr double kAngle = 40.0;
  const double label_height = rotate ? std::min(widest * std::sin(kAngle * M_PI / 180.0) + f.tick, height_px * 0.35) : f.tick * 1.6;
  const double bottom = height_px - pad - label_height - 6;

  const Ticks yt = value_ticks(lo, hi, bottom - top);
  const double left = pad + (chart.y_label.empty() ? 0 : f.label * 1.6) + max_label_width(yt, f.tick) + 9;
  const Area a{left, top, static_cast<double>(width_px) - pad - 4, bottom};
  const Scale sy{yt.lo, yt.hi, a.bottom, a.top};

  std::string out = open_svg(width_px, height_px, chart.title);
  draw_axes(out, a, yt, sy, nullptr, nullptr, f);
  const double slot = a.width() / static_cast<double>(std::max<std::size_t>(n_categories, 1));
  const double bar = slot * 0.8 / static_cast<double>(std::max<std::size_t>(n_series, 1));
  const double y0 = sy(std::clamp(0.0, yt.lo, yt.hi));
  for (std::size_t c = 0; c < n_categories; ++c) {
    const double slot_left = a.left + slot * static_cast<double>(c);
    for (std::size_t s = 0; s < n_series; ++s) {
      const double v = chart.values[s][c];
      if (!usable(v)) continue;
      const double y = sy(v);
      const std::string series = s < chart.series_names.size() ? chart.series_names[s] : "";
      out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="{}"><title>{}{}: {}</title></rect>)",
                         px(slot_left + slot * 0.1 + bar * static_cast<double>(s)), px(std::min(y, y0)), px(std::max(bar - 1.0, 1.0)),
                         px(std::abs(y - y0)), palette()[s % palette().size()], escape(chart.categories[c]),
                         series.empty() ? "" : " " + escape(series), escape(fmt::format("{:.4g}", v)));
    }
    const double cx = slot_left + 0.5 * slot;
    if (rotate) {
      out += fmt::format(R"svg(<text transform="translate({},{}) rotate(-{})" font-size="{}" text-anchor="end" fill="{}">{}</text>)svg",
                         px(cx + 3), px(a.bottom + 8), kAngle, px(f.tick), kTextColour, escape(chart.categories[c]));
    } else {
      out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" text-anchor="middle" fill="{}">{}</text>)", px(cx),
                         px(a.bottom + 6 + f.tick), px(f.tick), kTextColour, escape(chart.categories[c]));
    }
  }
  // Baseline at zero drawn over the bars.
  out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}"/>)", px(a.left), px(y0), px(a.right), px(y0), kAxisColour);
  if (!has_data) draw_no_data(out, a, f);
  draw_title(out, chart.title, 0.5 * width_px, pad + f.title, f);
  if (legend.rows > 0) {
    const Legend fitted = layout_legend(legend.entries, width_px - a.left - pad, f.tick);
    for (std::size_t i = 0; i < fitted.entries.size(); ++i) {
      const double x = a.left + fitted.positions[i].first;
      const double y = legend_top + f.tick * 1.45 * fitted.positions[i].second + f.tick * 0.725;
      out += fmt::format(R"(<rect x="{}" y="{}" width="12" height="10" fill="{}"/>)", px(x), px(y - 5), fitted.entries[i].colour);
      out += fmt::format(R"(<text x="{}" y="{}" font-size="{}" dominant-baseline="central" fill="{}">{}</text>)", px(x + kSwatch + 5 - 6),
                         px(y), px(f.tick), kTextColour, escape(fitted.entries[i].name));
    }
  }
  draw_y_label(out, chart.y_label, pad + f.label * 0.8, 0.5 * (a.top + a.bottom), f);
  return out + "</svg>";
}

}  // namespace hdm::report
