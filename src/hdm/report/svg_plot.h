#pragma once
// Plots for the HTML report, written as standalone SVG text (no library, no script, no external font):
// line plots with gaps, shaded x-ranges and a legend; grouped bar charts with negative bars below zero;
// and grids of small line plots ("small multiples", e.g. all 48 joint angles). Axes have 1-2-5 ticks
// with numbers and labels; colours come from a fixed colour-blind-friendly palette (Okabe & Ito).
// Every size is in CSS pixels. The output is well-formed XML, usable inline in HTML5 or as a .svg file.
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace hdm::report {

// One curve. x and y have the same length (and band_low, band_high when given). A NaN or infinite value in x or y (or a magnitude above
// 1e300) breaks the line into separate segments: a gap, never drawn as zero. An isolated point is drawn
// as a dot. Series of many points are reduced to at most four points per pixel column (first, minimum,
// maximum, last), which keeps every peak.
struct Series {
  Series() = default;
  Series(std::string name_, std::vector<double> x_, std::vector<double> y_, std::string style_ = "", std::string colour_ = "")
      : name(std::move(name_)), x(std::move(x_)), y(std::move(y_)), style(std::move(style_)), colour(std::move(colour_)) {}
  std::string name;
  std::vector<double> x, y;
  std::string style;   // "" solid line; "dashed"; "points" (dots, no line)
  std::string colour;  // a CSS colour ("#d62728"); "" takes the palette's colour of the series' place
  // A band drawn behind the curve in its colour, translucent (e.g. mean +- SD): empty, or one low and
  // one high value per x; a NaN at a point breaks the band there.
  std::vector<double> band_low, band_high;
};

// A vertical line across the plot at x (e.g. the foot off in a gait cycle), dashed, with a short label
// at its top (the labels of a plot's markers stack downward, so two close lines stay readable).
struct VerticalMarker {
  double x = 0.0;
  std::string colour;  // "" grey
  std::string label;
};

struct LinePlot {
  LinePlot() = default;
  LinePlot(std::string title_, std::string x_label_, std::string y_label_, std::vector<Series> series_ = {},
           std::vector<std::pair<double, double>> shaded_x_ = {})
      : title(std::move(title_)), x_label(std::move(x_label_)), y_label(std::move(y_label_)), series(std::move(series_)),
        shaded_x(std::move(shaded_x_)) {}
  std::string title, x_label, y_label;  // labels carry units, e.g. "time (s)", "torque (N·m)"
  std::vector<Series> series;
  std::vector<std::pair<double, double>> shaded_x;  // x-ranges shaded behind the curves (e.g. stance)
  std::vector<VerticalMarker> markers;
  // A fixed x range (both finite, lo < hi), e.g. 0..100 % of the gait cycle; otherwise from the data.
  double x_min = std::numeric_limits<double>::quiet_NaN(), x_max = std::numeric_limits<double>::quiet_NaN();
};

struct BarChart {
  std::string title, y_label;
  std::vector<std::string> categories;      // e.g. joint names, along the x axis
  std::vector<std::string> series_names;    // e.g. "positive", "negative"; one bar per series per category
  std::vector<std::vector<double>> values;  // [series][category]; negative bars go below zero; NaN: no bar
};

// The palette, in the order series get their colours.
const std::vector<std::string>& palette();

// Throws hdm::Error naming the plot and series when x and y lengths differ, or naming the chart when
// values does not have one row per series name and one value per category.
std::string svg_line_plot(const LinePlot& plot, int width_px = 640, int height_px = 300);
std::string svg_bar_chart(const BarChart& chart, int width_px = 800, int height_px = 320);

// Small multiples: the plots in a grid of `columns` columns (at least 1), each cell_width_px by
// cell_height_px, with fonts scaled down to the cell, as one SVG.
std::string svg_grid(const std::vector<LinePlot>& plots, int columns, int cell_width_px, int cell_height_px);

}  // namespace hdm::report
