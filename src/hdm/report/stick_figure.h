#pragma once
// Stick figures as inline SVG: panels of 2-D line drawings in metres (e.g. the body's side and front
// views at gait events, with the ground force as an arrow), all drawn at one common scale so that
// the panels compare, with a floor line at y = 0. Well-formed XML, like svg_plot.h.
#include <string>
#include <vector>

namespace hdm::report {

struct StickLine {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // m, y up
  std::string colour = "#333";
  double width_px = 3.0;
};

struct StickPanel {
  std::string title;
  std::vector<StickLine> lines;
  std::vector<StickLine> arrows;  // drawn with a head at (x1, y1)
  double centre_x = 0.0;          // m: the panel is centred here horizontally
};

// Panels in a grid of `columns` columns, cell_width_px by cell_height_px each; the scale fits the
// tallest and widest panel (at least 1 m tall and 1 m wide). Throws hdm::Error when columns < 1 or a size is not
// positive.
std::string svg_stick_figures(const std::vector<StickPanel>& panels, int columns, int cell_width_px, int cell_height_px,
                              const std::string& title);

}  // namespace hdm::report
