#pragma once
// Plots for the HTML report, written as standalone SVG text (no library, no script, no external font):
// line plots with gaps, shaded x-ranges and a legend; grouped bar charts with negative bars below zero;
// and grids of small line plots ("small multiples", e.g. all 48 joint angles). Axes have 1-2-5 ticks
// with numbers and labels; colours come from a fixed colour-blind-friendly palette (Okabe & Ito).
// Every size is in CSS pixels. The output is well-formed XML, usable inline in HTML5 or as a .svg file.
#include <string>
#include <utility>
#include <vector>

namespace hdm::report {

// One curve. x and y have the same length. A NaN or infinite value in x or y (or a magnitude above
// 1e300) breaks the line into separate segments: a gap, never drawn as zero. An isolated point is drawn
// as a dot. Series of many points are reduced to at most four points per pixel column (first, minimum,
// maximum, last), which keeps every peak.
struct Series {
  std::string name;
  std::vector<double> x, y;
  std::string style;  // "" solid line; "dashed"; "points" (dots, no line)
};

struct LinePlot {
  std::string title, x_label, y_label;  // labels carry units, e.g. "time (s)", "torque (N·m)"
  std::vector<Series> series;
  std::vector<std::pair<double, double>> shaded_x;  // x-ranges shaded behind the curves (e.g. stance)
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
